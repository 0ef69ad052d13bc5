# tests/editor: the editor's panels and worker without a window (ImGui's null backend:
# imgui_null.h). Labelled "editor": they link ImGui, so they are not run under the sanitizers.
mw_add_test(test_editor_panels test_worker.cpp test_relax_panel.cpp test_quality_panel.cpp)
target_link_libraries(test_editor_panels PRIVATE mw_editor_panels)
set_tests_properties(test_editor_panels PROPERTIES LABELS editor)
# The panels in the running editor under xvfb-run with lavapipe (--actions, screenshots).
if(TARGET meshwright-editor)
  mw_add_test(test_engine_editor_panels test_editor_window_panels.cpp)
  target_link_libraries(test_engine_editor_panels PRIVATE mw_editor_panels)
  add_dependencies(test_engine_editor_panels meshwright-editor)
  target_compile_definitions(test_engine_editor_panels PRIVATE MW_EDITOR_PATH="$<TARGET_FILE:meshwright-editor>"
                             MW_LVP_ICD="${MW_LVP_ICD}")
  set_tests_properties(test_engine_editor_panels PROPERTIES LABELS engine TIMEOUT 300)
endif()
# The penetration panel and its jobs (editor/app/penetration_panel.h) on the overlap sample.
if(TARGET mw_editor_penetration)
  mw_add_test(test_editor_penetration test_penetration_panel.cpp)
  target_link_libraries(test_editor_penetration PRIVATE mw_editor_penetration)
  set_tests_properties(test_editor_penetration PROPERTIES LABELS editor)
endif()
# The selection and part tree sections of the panel (editor/app/select_panel.h).
if(TARGET mw_editor_select_panel)
  mw_add_test(test_editor_select_panel test_select_panel.cpp)
  target_link_libraries(test_editor_select_panel PRIVATE mw_editor_select_panel)
  set_tests_properties(test_editor_select_panel PROPERTIES LABELS editor)
endif()
