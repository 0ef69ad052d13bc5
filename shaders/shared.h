// Bindings, push constants and sizes shared by the GLSL shaders and the C++ engine.
// Included by GLSL (#extension GL_GOOGLE_include_directive) and by engine/*.cpp; the C++
// side static_asserts the push-constant layout (engine/renderer.cpp).
#ifndef MW_SHADERS_SHARED_H
#define MW_SHADERS_SHARED_H

#ifdef __cplusplus
#include <glm/glm.hpp>
namespace mw::engine::gpu {
using mat4 = glm::mat4;
using vec4 = glm::vec4;
using uint = unsigned int;
#endif

// Descriptor set 0 of every pipeline (all storage buffers but the colour map).
#define MW_BINDING_POSITIONS 0      // float xyz per node, packed (3 floats a node)
#define MW_BINDING_TRI_INDEX 1      // 6 node indices per shell (two triangles; a tria's 2nd is degenerate);
                                    // also the index buffer of the fill draw
#define MW_BINDING_EDGE_NODES 2     // uvec2 node pair per interior (plain) unique edge
#define MW_BINDING_SHELL_PART 3     // part index per shell
#define MW_BINDING_PART_COLOR 4     // vec4 colour per part
#define MW_BINDING_FIELD 5          // float scalar per node or per shell (see DrawPush::field_kind)
#define MW_BINDING_COLORMAP 6       // sampler1D colour map, MW_COLORMAP_TEXELS RGBA8 texels
#define MW_BINDING_SHELL_QUALITY 7  // uvec4 per shell: failure mask, warning mask, shape bits, 0
#define MW_BINDING_GLYPHS 8         // uvec2 per glyph: shell, criterion | (failure << 8)
#define MW_BINDING_GLYPH_DRAW 9     // VkDrawIndirectCommand written by glyphs.comp
#define MW_BINDING_FEATURE_EDGES 10 // uvec4 per emphasised edge: node a, node b, MW_EDGE_*, 0
#define MW_BINDING_SELECTED_NODES 11 // uint node index per selected node (octahedron glyphs)
#define MW_BINDING_LOD_TRI_SHELL 12 // level-of-detail sets: the shell each LOD triangle stands for
#define MW_BINDING_LOD_FIELD 13     // level-of-detail sets: per cluster, the largest and smallest node field value
#define MW_BINDING_LOD_TRI_FIELD 14 // level-of-detail sets: per triangle, the largest and smallest shell field
                                    // value around its corners
#define MW_BINDING_COUNT 15

// Classes of emphasised edges (the interior wireframe is drawn apart, thinner and faded).
#define MW_EDGE_FEATURE 1      // crease or part border
#define MW_EDGE_FREE 2         // free edge (one shell)
#define MW_EDGE_NON_MANIFOLD 3 // three or more shells (T-junction)

// Quality glyphs: one per criterion bit set in the failure or warning mask of a shell; the
// criterion numbers are core/quality/quality_flags.h's Criterion values.
#define MW_GLYPH_WORKGROUP 64    // glyphs.comp local size
// Linear invocation index of a 2D dispatch (x is capped at 65535 groups, the guaranteed limit:
// 1e7 shells need 156k groups of 64).
#define MW_LINEAR_ID(local) ((gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * (local) + gl_LocalInvocationID.x)
#define MW_VERTS_PER_GLYPH 6     // every glyph is two triangles (a thick segment or a marker)
#define MW_VERTS_PER_MARKER 3    // a level-of-detail cluster marker is one triangle
#define MW_VERTS_PER_FEATURE_EDGE 6  // an emphasised edge is a screen-space quad (no wide lines needed)
#define MW_MODE_GLYPH 2
#define MW_MODE_FEATURE 3
#define MW_MODE_NODES 4          // selected nodes: octahedra, light_dir.z = radius in pixels
#define MW_MODE_GLYPH_LOD 5      // level of detail: one marker per cluster holding flagged shells
#define MW_VERTS_PER_OCTAHEDRON 24  // 8 triangles
#define MW_SHAPE_WARP_DIAGONAL_13 1u  // shape bit: the quad bends most about corners 1-3

#define MW_COLORMAP_TEXELS 256

// Scalar field kinds in DrawPush::field_kind.
#define MW_FIELD_NONE 0  // per-part colours
#define MW_FIELD_NODE 1  // one value per node, interpolated
#define MW_FIELD_SHELL 2 // one value per shell, flat
#define MW_FIELD_HIDE_BELOW 0x100u  // flag or-ed into field_kind: below the threshold is not drawn
#define MW_FIELD_LOD 0x200u         // flag or-ed into field_kind: the fill draws a level of detail
#define MW_FIELD_LOW_WORSE 0x400u   // flag: a level of detail shows its clusters' smallest values, not largest
#define MW_FIELD_NAMED_TRIS 0x800u  // flag: the fill's triangles name their shell (lod_tri_shell), over the
                                    // nodes themselves (Renderer::draw_exact)
#define MW_FIELD_ALERT_MARKED 0x1000u  // flag: values of MW_ALERT_MIN_VALUE and more drawn in the
                                       // alerting pattern (FieldDisplay::alert_marked; perforations)
#define MW_ALERT_MIN_VALUE 1e29         // the marked stand-in is 1e38 (editor/common/fields.h): across a
                                        // shell from a marked node nearly all of it stays above this
#define MW_ALERT_RGB_A 1.0, 0.0, 0.85   // the pattern's stripes: magenta (engine/legend.h kAlertColor)
#define MW_ALERT_RGB_B 0.16, 0.0, 0.14  // and near black
#define MW_ALERT_STRIPE_PIXELS 4.0      // stripe width along the screen diagonal

// Vertices each shell contributes to the fill draw (indexed); each interior edge to the edge draw.
#define MW_VERTS_PER_SHELL_FILL 6
#define MW_VERTS_PER_EDGE 2

// Draw modes in DrawPush::mode.
#define MW_MODE_FILL 0
#define MW_MODE_EDGE 1

// Push constants of the shell and edge draws: 128 bytes, the Vulkan minimum guaranteed size.
// In the edge, feature and glyph modes light_dir carries the screen instead of the light:
// xy = viewport size in pixels, z = line width in pixels, w = the projected edge length in
// pixels below which interior edges are not drawn (they fade in up to 4x that length).
struct DrawPush {
  mat4 view_proj;     // world -> clip (Vulkan clip space: y down, depth 0..1)
  vec4 light_dir;     // xyz: unit direction towards the light (world); w: field range minimum
  vec4 eye;           // xyz: camera position (world); w: 1 perspective, 0 orthographic
  vec4 view_dir;      // xyz: camera forward (world), for orthographic views; w: field range maximum
  uint edge_rgba;     // wireframe colour, packUnorm4x8 (r in the low byte)
  uint mode;          // MW_MODE_*
  uint field_kind;    // MW_FIELD_*
  float threshold;    // field values below it are not drawn (transparent); -inf: all drawn
};

#ifdef __cplusplus
}  // namespace mw::engine::gpu
#endif
#endif
