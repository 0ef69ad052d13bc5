# tests/topology: mw_add_test() lines of this area.
mw_add_test(test_topology test_topology.cpp test_topology_twin.cpp)
mw_add_test(test_solid_faces test_solid_faces.cpp)

