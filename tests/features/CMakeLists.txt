# tests/features: feature lines shared by relaxation, drawing and selection; feature regions.
mw_add_test(test_feature_region test_feature_region.cpp)
