#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(push_constant) uniform Push { DrawPush pc; };
layout(location = 0) out vec4 out_color;

// The octahedron of nodes.vert seen from the camera: a diamond whose four quadrants are the
// four faces around the tip nearest the camera (view +z; gl_PointCoord's y runs down the
// screen like the octahedron's +y tip), shaded as nodes.frag shades them.
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  if (abs(d.x) + abs(d.y) > 1.0) discard;
  vec3 n = normalize(vec3(d.x < 0.0 ? -1.0 : 1.0, d.y < 0.0 ? -1.0 : 1.0, 1.0));
  float l = 0.75 + 0.25 * max(dot(n, normalize(vec3(0.3, -0.5, -0.8))), 0.0);
  float alpha = float(pc.edge_rgba >> 24) / 255.0;
  out_color = vec4(vec3(l), alpha);
}
