# Visible-only selection: scene build, refit, Embree ID image, query against brute force.
add_executable(bench_visibility bench_visibility.cpp)
target_link_libraries(bench_visibility PRIVATE mw::core mw::warnings)
target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR})

# The floor of an exact query of this design on this machine: ray throughput by scene set-up,
# order and packet width, and the share of nodes image data can decide.
add_executable(bench_visibility_floor bench_visibility_floor.cpp)
target_link_libraries(bench_visibility_floor PRIVATE mw::core mw::warnings)
target_include_directories(bench_visibility_floor PRIVATE ${PROJECT_SOURCE_DIR})
