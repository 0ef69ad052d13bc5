# Geodesic distances over a selection (core/geodesic) against Dijkstra in the same run.
add_executable(bench_geodesic bench_geodesic.cpp)
target_link_libraries(bench_geodesic PRIVATE mw::core mw::warnings)
target_include_directories(bench_geodesic PRIVATE ${PROJECT_SOURCE_DIR})
