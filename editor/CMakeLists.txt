# The executables: `meshwright` (command line) and `meshwright-editor` (the window).
add_executable(meshwright
  cli/main.cpp
  cli/cli_common.cpp
  cli/cli_json.cpp
  cli/cmd_info.cpp
  cli/cmd_convert.cpp
  cli/cmd_generate.cpp
  cli/cmd_check.cpp
  cli/cmd_relax.cpp
  cli/cmd_edit.cpp
  cli/cmd_penetration.cpp
  cli/written_guard.cpp
)
target_link_libraries(meshwright PRIVATE mw::core CLI11::CLI11 nlohmann_json::nlohmann_json mw::warnings)
# `render` needs the engine; without it (sanitizer builds of the core) the command is left out.
if(MW_BUILD_ENGINE)
  # The scalar fields render and the editor colour by (values, unit, range, legend title).
  add_library(mw_fields STATIC common/fields.cpp)
  target_link_libraries(mw_fields PUBLIC mw::engine PRIVATE mw::warnings)
  target_sources(meshwright PRIVATE cli/cmd_render.cpp common/png_write.cpp)
  target_link_libraries(meshwright PRIVATE mw_fields mw::engine)  # render: engine + stb (header-only, /usr/include/stb)
  target_compile_definitions(meshwright PRIVATE MW_HAVE_ENGINE=1)
endif()

# The windowed editor: GLFW + Vulkan + Dear ImGui. The ImGui GLFW and Vulkan backends are built
# from the sources libimgui-dev installs (Debian ships them as examples, not in libimgui.so).
if(MW_BUILD_ENGINE)
  find_package(glfw3 REQUIRED)
  find_package(Vulkan REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  set(MW_IMGUI_BACKENDS "/usr/share/doc/libimgui-dev/examples/backends" CACHE PATH
      "Directory with imgui_impl_glfw.cpp and imgui_impl_vulkan.cpp (dpkg -L libimgui-dev)")
  add_library(mw_imgui_backends STATIC
    ${MW_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
    ${MW_IMGUI_BACKENDS}/imgui_impl_vulkan.cpp)
  target_include_directories(mw_imgui_backends PUBLIC /usr/include/imgui/backends)
  target_link_libraries(mw_imgui_backends PUBLIC PkgConfig::IMGUI glfw Vulkan::Vulkan)
  target_compile_options(mw_imgui_backends PRIVATE -w)  # third-party sources: not our warnings

  # The history panel and compare view without ImGui, so tests drive them headless.
  add_library(mw_editor_compare STATIC app/history_compare.cpp)
  target_link_libraries(mw_editor_compare PUBLIC mw::engine PRIVATE mw::warnings)
  # The manipulator and the deformation's drag without ImGui (tests/engine/test_deform_tool.cpp).
  add_library(mw_editor_deform STATIC app/deform_tool.cpp)
  target_link_libraries(mw_editor_deform PUBLIC mw::core PRIVATE mw::warnings)
  # The selection tools and the part tree without ImGui (tests/engine/test_selection_tool.cpp).
  add_library(mw_editor_select STATIC app/selection_tool.cpp app/part_tree.cpp)
  target_link_libraries(mw_editor_select PUBLIC mw::engine PRIVATE mw::warnings)
  # Their panel sections (ImGui, no window): tests/editor/test_select_panel.cpp.
  add_library(mw_editor_select_panel STATIC app/select_panel.cpp)
  target_link_libraries(mw_editor_select_panel PUBLIC mw_editor_select PkgConfig::IMGUI PRIVATE mw::warnings)
  # The worker thread and the quality and relaxation panels (ImGui, no window): tests/editor.
  add_library(mw_editor_panels STATIC app/worker.cpp app/relax_panel.cpp app/quality_panel.cpp)
  target_link_libraries(mw_editor_panels PUBLIC mw::core PkgConfig::IMGUI PRIVATE mw::warnings)
  # The input replay's format, schedule, recorder and frame log without a window
  # (tests/engine/test_replay_format.cpp; docs/editor-replay.md).
  add_library(mw_editor_replay STATIC app/replay.cpp app/input_keys.cpp)
  target_link_libraries(mw_editor_replay PUBLIC mw::core glfw PRIVATE mw::warnings)  # glfw: its key codes (header)
  # The session script, recent files and the two views' states without ImGui (tests/engine/test_session_script.cpp).
  add_library(mw_editor_session STATIC app/session_script.cpp app/recent_files.cpp app/views.cpp)
  target_link_libraries(mw_editor_session PUBLIC mw_editor_deform mw_editor_compare mw::core nlohmann_json::nlohmann_json
                        PRIVATE mw::warnings)
  add_executable(meshwright-editor app/editor_main.cpp app/editor_panel.cpp app/editor_actions.cpp app/editor_deform.cpp app/input.cpp app/editor_jobs.cpp app/editor_quality.cpp
                 app/editor_replay.cpp app/editor_shell.cpp common/png_write.cpp)
  target_link_libraries(meshwright-editor PRIVATE mw_editor_replay mw_editor_panels mw_editor_compare mw_editor_deform mw_editor_session mw::engine mw_imgui_backends CLI11::CLI11 mw::warnings)
  target_link_libraries(meshwright-editor PRIVATE mw_fields)  # editor/common/fields.h
  # The penetration panel without a window (tests/editor/test_penetration_panel.cpp) and its glue.
  add_library(mw_editor_penetration STATIC app/penetration_panel.cpp)
  target_link_libraries(mw_editor_penetration PUBLIC mw_editor_panels mw_fields PkgConfig::IMGUI PRIVATE mw::warnings)
  target_sources(meshwright-editor PRIVATE app/editor_penetration.cpp)
  target_link_libraries(meshwright-editor PRIVATE mw_editor_penetration)
  target_sources(meshwright-editor PRIVATE app/editor_select.cpp)  # the selection tools and part tree
  target_link_libraries(meshwright-editor PRIVATE mw_editor_select mw_editor_select_panel)
endif()
