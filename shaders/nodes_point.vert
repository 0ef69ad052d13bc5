#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, set = 0, binding = MW_BINDING_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = MW_BINDING_SELECTED_NODES) readonly buffer Selected { uint selected[]; };
layout(push_constant) uniform Push { DrawPush pc; };

// Large selections (Renderer::kNodeSpriteThreshold and more): each selected node is one point
// sprite, pc.light_dir.z pixels from centre to tip (the renderer clamps it to the device's point
// size range), instead of nodes.vert's 24-vertex octahedron; nodes_point.frag cuts the
// octahedron's outline (a diamond) out of it and shades it the same.
void main() {
  uint node = selected[uint(gl_VertexIndex)];
  gl_Position = pc.view_proj * vec4(pos[3 * node], pos[3 * node + 1], pos[3 * node + 2], 1.0);
  gl_PointSize = 2.0 * pc.light_dir.z;
}
