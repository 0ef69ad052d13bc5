# tests/edit: the edit layer (edits, history, document)
mw_add_test(test_edit test_edit.cpp test_history.cpp test_document.cpp test_document_select.cpp)
# Relaxation after release (issue #15): relax_local_edit and deform + relax as one step.
mw_add_test(test_relax_local_edit test_relax_local.cpp)
