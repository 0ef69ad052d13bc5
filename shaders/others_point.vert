#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(std430, set = 0, binding = MW_OTHERS_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = MW_OTHERS_POINTS) readonly buffer Points { uvec2 points[]; };
layout(std430, set = 0, binding = MW_OTHERS_COLORS) readonly buffer Colors { vec4 colors[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) flat out vec4 out_color;
layout(location = 1) out vec2 out_offset;

// Masses and other one-node elements as point sprites pc.light_dir.z pixels in radius: a
// square (two triangles) that others_point.frag rounds.
const vec2 kCorners[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
  uvec2 pt = points[uint(gl_VertexIndex) / MW_VERTS_PER_OTHER_POINT];
  vec2 corner = kCorners[uint(gl_VertexIndex) % MW_VERTS_PER_OTHER_POINT];
  uint c = (pc.field_kind & 0xFFu) == MW_FIELD_NONE ? pt.y : 0u;
  out_color = colors[c];
  out_offset = corner;
  vec4 p = pc.view_proj * vec4(pos[3 * pt.x], pos[3 * pt.x + 1], pos[3 * pt.x + 2], 1.0);
  p.xy += corner * pc.light_dir.z * 2.0 / pc.light_dir.xy * p.w;
  gl_Position = p;
}
