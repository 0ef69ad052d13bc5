#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, set = 0, binding = MW_BINDING_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = MW_BINDING_FIELD) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = MW_BINDING_LOD_FIELD) readonly buffer LodField { float lod_field[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) out vec3 out_world;
layout(location = 2) out float out_value;

// Indexed fill draw: the index buffer holds node indices, so gl_VertexIndex is the node and the
// vertex cache shades each node about once; the fragment shader finds the shell from
// gl_PrimitiveID (two triangles per shell). With MW_FIELD_LOD the vertices are the clusters of a
// level of detail (engine/lod.h), which carry the worst node value of their members (largest, or
// smallest with MW_FIELD_LOW_WORSE).
void main() {
  uint node = uint(gl_VertexIndex);
  vec3 p = vec3(pos[3 * node], pos[3 * node + 1], pos[3 * node + 2]);
  out_world = p;
  bool lod = (pc.field_kind & MW_FIELD_LOD) != 0u;
  uint worst = (pc.field_kind & MW_FIELD_LOW_WORSE) != 0u ? 1u : 0u;
  out_value = (pc.field_kind & 0xFFu) == MW_FIELD_NODE ? (lod ? lod_field[2u * node + worst] : field[node]) : 0.0;
  gl_Position = pc.view_proj * vec4(p, 1.0);
}
