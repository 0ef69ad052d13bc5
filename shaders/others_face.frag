#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(std430, set = 0, binding = MW_OTHERS_FACE_COLOR) readonly buffer FaceColor { uint face_color[]; };
layout(std430, set = 0, binding = MW_OTHERS_COLORS) readonly buffer Colors { vec4 colors[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) in vec3 in_world;
layout(location = 0) out vec4 out_color;
layout(location = 1) out uint out_id;

// Lit as shell.frag lights shells (two-sided facet normal, camera headlight), in the part colour;
// in a field view the neutral colour (fields are shell fields). The ID is 0: a pick on a solid
// face names no shell, and a shell it hides is not picked through it.
void main() {
  uint face = uint(gl_PrimitiveID) >> 1;  // two triangles a face
  vec3 n = normalize(cross(dFdx(in_world), dFdy(in_world)));
  vec3 to_eye = pc.eye.w > 0.5 ? normalize(pc.eye.xyz - in_world) : -pc.view_dir.xyz;
  if (dot(n, to_eye) < 0.0) n = -n;
  float diffuse = max(dot(n, pc.light_dir.xyz), 0.0);
  uint c = (pc.field_kind & 0xFFu) == MW_FIELD_NONE ? face_color[face] : 0u;
  out_color = vec4(colors[c].rgb * (0.25 + 0.75 * diffuse), 1.0);
  out_id = 0u;
}
