# tests/edit_script: the edit-script model (core/edit/script.h): parsing, checking, the docs' examples.
mw_add_test(test_edit_script test_script_parse.cpp)
target_compile_definitions(test_edit_script PRIVATE MW_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
