# tests/journal: the crash-safe edit journal (core/edit/journal.h). The crash test spawns
# journal_crash_child and kills it with SIGKILL.
add_executable(journal_crash_child journal_crash_child.cpp)
target_link_libraries(journal_crash_child PRIVATE mw::core mw::warnings)
target_include_directories(journal_crash_child PRIVATE ${PROJECT_SOURCE_DIR})

mw_add_test(test_journal test_journal.cpp test_journal_format.cpp)
add_dependencies(test_journal journal_crash_child)
target_compile_definitions(test_journal PRIVATE MW_JOURNAL_CHILD="$<TARGET_FILE:journal_crash_child>")
