# tests/edit: the edit layer (edits, history, document)
mw_add_test(test_edit test_edit.cpp test_history.cpp test_document.cpp test_document_select.cpp)
