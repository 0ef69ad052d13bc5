# tests/deform: deformation weights, motions, the grab session and the deform script step (issue 15)
mw_add_test(test_deform test_weights.cpp test_deform.cpp test_deform_script.cpp)
