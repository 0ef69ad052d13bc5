# mw::engine: the Vulkan renderer (issue #5). Sources and shader compilation are listed here.
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_program(MW_GLSLANG glslangValidator REQUIRED)

# One custom command per shader stage: GLSL -> SPIR-V as a C array header (kShellVert ...),
# so the binaries need no shader files at run time.
set(mw_shader_dir ${PROJECT_SOURCE_DIR}/shaders)
set(mw_spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${mw_spirv_dir})
set(mw_spirv_headers)
function(mw_add_shader file var)
  set(out ${mw_spirv_dir}/${file}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${MW_GLSLANG} -V --target-env vulkan1.2 --vn ${var} -I${mw_shader_dir}
            -o ${out} ${mw_shader_dir}/${file}
    DEPENDS ${mw_shader_dir}/${file} ${mw_shader_dir}/shared.h ${mw_shader_dir}/others_shared.h
    COMMENT "glslang ${file}" VERBATIM)
  set(mw_spirv_headers ${mw_spirv_headers} ${out} PARENT_SCOPE)
endfunction()
mw_add_shader(shell.vert kShellVert)
mw_add_shader(shell.frag kShellFrag)
mw_add_shader(edge.vert kEdgeVert)
mw_add_shader(edge.frag kEdgeFrag)
mw_add_shader(feature.vert kFeatureVert)
mw_add_shader(feature.frag kFeatureFrag)
mw_add_shader(glyph.vert kGlyphVert)
mw_add_shader(glyph.frag kGlyphFrag)
mw_add_shader(glyphs.comp kGlyphsComp)
mw_add_shader(nodes.vert kNodesVert)
mw_add_shader(nodes.frag kNodesFrag)
mw_add_shader(nodes_point.vert kNodesPointVert)
mw_add_shader(nodes_point.frag kNodesPointFrag)
# Solids, beams, springs and masses (renderer_others.cpp; their edges reuse edge.vert/edge.frag).
mw_add_shader(others_face.vert kOthersFaceVert)
mw_add_shader(others_face.frag kOthersFaceFrag)
mw_add_shader(others_line.vert kOthersLineVert)
mw_add_shader(others_line.frag kOthersLineFrag)
mw_add_shader(others_point.vert kOthersPointVert)
mw_add_shader(others_point.frag kOthersPointFrag)
add_custom_target(mw_shaders DEPENDS ${mw_spirv_headers})

add_library(mw_engine
  context.cpp
  target.cpp
  renderer.cpp
  renderer_lod.cpp
  renderer_others.cpp
  lod.cpp
  legend.cpp
  swapchain.cpp
  ${mw_spirv_headers}
)
add_library(mw::engine ALIAS mw_engine)
add_dependencies(mw_engine mw_shaders)
target_include_directories(mw_engine PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${mw_spirv_dir})
target_link_libraries(mw_engine PUBLIC mw::core Vulkan::Vulkan glm::glm PRIVATE mw::warnings)
