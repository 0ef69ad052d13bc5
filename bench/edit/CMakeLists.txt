# Undo/redo history benchmark (bench/edit).
add_executable(bench_history bench_history.cpp)
target_link_libraries(bench_history PRIVATE mw::core mw::warnings)
target_include_directories(bench_history PRIVATE ${PROJECT_SOURCE_DIR})
