# The automatic penetration fix (issue 17): 1e4 penetrating nodes against the unsmoothed per-node push.
add_executable(bench_penetration_fix bench_penetration_fix.cpp)
target_link_libraries(bench_penetration_fix PRIVATE mw::core mw::warnings)
target_include_directories(bench_penetration_fix PRIVATE ${PROJECT_SOURCE_DIR})
# The check on generated assemblies of 1e5..1e7 shells beside the brute-force reference.
add_executable(bench_penetration bench_penetration.cpp)
target_link_libraries(bench_penetration PRIVATE mw::core mw::warnings)
target_include_directories(bench_penetration PRIVATE ${PROJECT_SOURCE_DIR})
