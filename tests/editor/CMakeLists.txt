# tests/editor: the editor's panels and worker without a window (ImGui's null backend:
# imgui_null.h). Labelled "editor": they link ImGui, so they are not run under the sanitizers.
mw_add_test(test_editor_panels test_worker.cpp test_relax_panel.cpp)
target_link_libraries(test_editor_panels PRIVATE mw_editor_panels)
set_tests_properties(test_editor_panels PROPERTIES LABELS editor)
