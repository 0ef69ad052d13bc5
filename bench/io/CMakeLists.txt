# I/O benchmark (bench/io): bench_io, see bench/README.md.
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE mw::core CLI11::CLI11 nlohmann_json::nlohmann_json mw::warnings)

# Throughput of the Abaqus reader and writer on generated decks (prints MB/s).
add_executable(bench_abaqus_io bench_abaqus_io.cpp)
target_link_libraries(bench_abaqus_io PRIVATE mw::core mw::warnings)
target_include_directories(bench_abaqus_io PRIVATE ${PROJECT_SOURCE_DIR})

# The floor of a Nastran read on this machine: the deck into a string, its lines, its numbers.
add_executable(bench_nastran_floor bench_nastran_floor.cpp)
target_link_libraries(bench_nastran_floor PRIVATE mw::core mw::warnings)

# The fresh-deck export split into text formatting and the synced write (prints MB/s).
add_executable(bench_export bench_export.cpp)
target_link_libraries(bench_export PRIVATE mw::core mw::warnings)
target_include_directories(bench_export PRIVATE ${PROJECT_SOURCE_DIR})
