# Deformation benchmark (issue #15): prepare, weights, one drag step with the preview's
# incremental quality against a full evaluation, commit.
add_executable(bench_deform bench_deform.cpp)
target_link_libraries(bench_deform PRIVATE mw::core mw::warnings)
target_include_directories(bench_deform PRIVATE ${PROJECT_SOURCE_DIR})
