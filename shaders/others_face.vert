#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(std430, set = 0, binding = MW_OTHERS_POSITIONS) readonly buffer Positions { float pos[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) out vec3 out_world;

// Indexed fill of the solids' boundary faces, as shell.vert: the index is the (compact) node.
void main() {
  uint node = uint(gl_VertexIndex);
  vec3 p = vec3(pos[3 * node], pos[3 * node + 1], pos[3 * node + 2]);
  out_world = p;
  gl_Position = pc.view_proj * vec4(p, 1.0);
}
