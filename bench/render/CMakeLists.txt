# Rendering benchmark (bench/render): frame time per pass with GPU timestamps.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE mw::engine mw::warnings)
# The editor's manipulator drag at 1e6 elements (issue #16): drag, preview upload, glyphs, draw, release.
if(TARGET mw_editor_deform)
  add_executable(bench_drag_preview bench_drag_preview.cpp)
  target_link_libraries(bench_drag_preview PRIVATE mw_editor_deform mw::engine mw::warnings)
endif()
