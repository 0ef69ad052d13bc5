# tests/geodesic: geodesic distances over a shell region (core/geodesic)
mw_add_test(test_geodesic test_geodesic.cpp)
