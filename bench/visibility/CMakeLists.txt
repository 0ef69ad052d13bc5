# Visible-only selection: scene build, refit, Embree ID image, query against brute force.
add_executable(bench_visibility bench_visibility.cpp)
target_link_libraries(bench_visibility PRIVATE mw::core mw::warnings)
target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR})
