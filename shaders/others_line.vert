#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(std430, set = 0, binding = MW_OTHERS_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = MW_OTHERS_LINES) readonly buffer Lines { uvec4 lines[]; };
layout(std430, set = 0, binding = MW_OTHERS_COLORS) readonly buffer Colors { vec4 colors[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) flat out vec4 out_color;

vec4 clip_of(uint n) { return pc.view_proj * vec4(pos[3 * n], pos[3 * n + 1], pos[3 * n + 2], 1.0); }

// Beams, bars, springs and dampers as screen-space quads pc.light_dir.z pixels wide (as
// feature.vert draws feature lines), in their part colour, darkened to stand out on surfaces.
void main() {
  uvec4 e = lines[uint(gl_VertexIndex) / MW_VERTS_PER_OTHER_LINE];
  uint k = uint(gl_VertexIndex) % MW_VERTS_PER_OTHER_LINE;
  vec4 a = clip_of(e.x), b = clip_of(e.y);
  uint c = (pc.field_kind & 0xFFu) == MW_FIELD_NONE ? e.z : 0u;
  out_color = vec4(colors[c].rgb * 0.7, 1.0);
  bool at_b = k == 1u || k == 2u || k == 4u;
  float side = (k == 2u || k == 4u || k == 5u) ? 1.0 : -1.0;
  vec4 p = at_b ? b : a;
  if (a.w <= 0.0 || b.w <= 0.0) {
    gl_Position = p;
    return;
  }
  vec2 d = (b.xy / b.w - a.xy / a.w) * pc.light_dir.xy;
  float l = length(d);
  vec2 n = l > 1e-12 ? vec2(-d.y, d.x) / l : vec2(0.0);
  p.xy += n * side * pc.light_dir.z / pc.light_dir.xy * p.w;
  gl_Position = p;
}
