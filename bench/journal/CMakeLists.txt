# Edit journal benchmark (bench/journal): append with fdatasync, read and replay, against
# whole-array snapshots.
add_executable(bench_journal bench_journal.cpp)
target_link_libraries(bench_journal PRIVATE mw::core mw::warnings)
target_include_directories(bench_journal PRIVATE ${PROJECT_SOURCE_DIR})
