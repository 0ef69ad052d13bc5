# Geodesic distances over a region of the shells (core/geodesic): d_origin and d_border of the
# deformation weights (paper, section 3, equation (1)). Its own library: it uses only header
# types of core (Model, Topology, Result, Vec3) and no mw_core symbol, so mw_core links it and
# everything that links mw::core gets it.
add_library(mw_geodesic STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/geodesic.cpp
)
add_library(mw::geodesic ALIAS mw_geodesic)
target_include_directories(mw_geodesic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mw_geodesic PUBLIC TBB::tbb PRIVATE mw::warnings)
target_compile_features(mw_geodesic PUBLIC cxx_std_20)
