# Feature-region growth (core/select/feature_region.h) against a full feature pass + flood fill.
add_executable(bench_region bench_region.cpp)
target_link_libraries(bench_region PRIVATE mw::core mw::warnings)
target_include_directories(bench_region PRIVATE ${PROJECT_SOURCE_DIR})
