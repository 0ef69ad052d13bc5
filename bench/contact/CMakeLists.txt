# The automatic penetration fix (issue 17): 1e4 penetrating nodes against the unsmoothed per-node push.
add_executable(bench_penetration_fix bench_penetration_fix.cpp)
target_link_libraries(bench_penetration_fix PRIVATE mw::contact mw::core mw::warnings)
target_include_directories(bench_penetration_fix PRIVATE ${PROJECT_SOURCE_DIR})
