# Lasso selection (rasterise + test vs brute force) and element-ring growth (issue 14).
add_executable(bench_lasso bench_lasso.cpp)
target_link_libraries(bench_lasso PRIVATE mw::core mw::warnings)
target_include_directories(bench_lasso PRIVATE ${PROJECT_SOURCE_DIR})
