#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, set = 0, binding = MW_BINDING_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = MW_BINDING_TRI_INDEX) readonly buffer TriIndex { uint tri_index[]; };
layout(std430, set = 0, binding = MW_BINDING_SHELL_QUALITY) readonly buffer Quality { uvec4 shell_quality[]; };
layout(std430, set = 0, binding = MW_BINDING_GLYPHS) readonly buffer Glyphs { uvec2 glyphs[]; };
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) flat out uint out_fail;

// Criterion numbers of core/quality/quality_flags.h.
const uint kWarpage = 0u, kAspect = 1u, kQuadMin = 2u, kQuadMax = 3u, kTriaMin = 4u, kTriaMax = 5u,
           kSkew = 6u, kMinEdge = 9u, kTimeStep = 10u, kCluster = 11u, kVerdictAspect = 14u,
           kVerdictWarpage = 16u, kVerdictSkew = 17u;

vec3 node_pos(uint n) { return vec3(pos[3 * n], pos[3 * n + 1], pos[3 * n + 2]); }

// Screen-space quad of `width` pixels around the segment a-b, corner k of (a,-) (b,-) (b,+)
// (a,-) (b,+) (a,+).
vec4 thick_segment(vec3 wa, vec3 wb, uint k, float width) {
  vec4 a = pc.view_proj * vec4(wa, 1.0), b = pc.view_proj * vec4(wb, 1.0);
  bool at_b = k == 1u || k == 2u || k == 4u;
  float side = (k == 2u || k == 4u || k == 5u) ? 1.0 : -1.0;
  vec4 p = at_b ? b : a;
  if (a.w <= 0.0 || b.w <= 0.0) return p;
  vec2 d = (b.xy / b.w - a.xy / a.w) * pc.light_dir.xy;
  float l = length(d);
  vec2 n = l > 1e-12 ? vec2(-d.y, d.x) / l : vec2(0.0);
  p.xy += n * side * width / pc.light_dir.xy * p.w;
  return p;
}

// Interior angle at corner i of the polygon c[0..m).
float corner_angle(vec3 c[4], uint m, uint i) {
  vec3 u = c[(i + 1u) % m] - c[i], v = c[(i + m - 1u) % m] - c[i];
  float lu = length(u), lv = length(v);
  return lu > 0.0 && lv > 0.0 ? acos(clamp(dot(u, v) / (lu * lv), -1.0, 1.0)) : 0.0;
}

// Glyph shapes (issue #5): the bending diagonal for warpage; the shortest edge for minimum edge
// length and time step; a wedge in the offending corner for angle criteria; a bar along the
// longest edge for aspect ratio; the line between opposite edge midpoints for skew; the
// shrunken triangle itself for a triangle cluster; a diamond at the centre for the rest
// (Jacobian, taper, orientation, degenerate).
void main() {
  if (pc.mode == MW_MODE_GLYPH_LOD) {
    // A level of detail: g = (cluster, failure | share << 8); one screen-space triangle (a
    // warning sign) centred on the cluster, which stands for shells of a few pixels or less.
    // Its size grows with the share of the cluster's shells that are flagged (area in
    // proportion, up to light_dir.z pixels "radius"; a failure stays at least a pixel), so a far
    // view shows where the bad elements gather rather than one blot. One triangle, not two:
    // on a software rasteriser a marker costs per triangle.
    uvec2 g = glyphs[uint(gl_VertexIndex) / MW_VERTS_PER_MARKER];
    uint k = uint(gl_VertexIndex) % MW_VERTS_PER_MARKER;
    out_fail = g.y & 1u;
    float share = float(g.y >> 8) / 255.0;
    float radius = max(out_fail != 0u ? 1.2 : 0.6, pc.light_dir.z * sqrt(share));
    vec4 c = pc.view_proj * vec4(node_pos(g.x), 1.0);
    const vec2 corner[3] = vec2[3](vec2(0, -1.3), vec2(-1.125, 0.65), vec2(1.125, 0.65));
    c.xy += corner[k] * 2.0 * radius / pc.light_dir.xy * c.w;
    gl_Position = c;
    return;
  }
  uvec2 g = glyphs[uint(gl_VertexIndex) / MW_VERTS_PER_GLYPH];
  uint k = uint(gl_VertexIndex) % MW_VERTS_PER_GLYPH;
  uint b = MW_VERTS_PER_SHELL_FILL * g.x;
  uint n3 = tri_index[b + 5];
  bool tria = n3 == tri_index[b + 2];
  uint m = tria ? 3u : 4u;
  vec3 c[4] = vec3[4](node_pos(tri_index[b]), node_pos(tri_index[b + 1]), node_pos(tri_index[b + 2]), node_pos(n3));
  vec3 centre = tria ? (c[0] + c[1] + c[2]) / 3.0 : 0.25 * (c[0] + c[1] + c[2] + c[3]);
  uint crit = g.y & 0xFFu;
  out_fail = g.y >> 8;
  // The element's size on screen: its longer diagonal (a triangle: its longest edge), in pixels.
  vec4 p0 = pc.view_proj * vec4(c[0], 1.0), p1 = pc.view_proj * vec4(c[1], 1.0);
  vec4 p2 = pc.view_proj * vec4(c[2], 1.0), p3 = pc.view_proj * vec4(c[3], 1.0);
  float elem_px = 1e6;
  if (p0.w > 0.0 && p1.w > 0.0 && p2.w > 0.0 && p3.w > 0.0) {
    vec2 s0 = p0.xy / p0.w * 0.5 * pc.light_dir.xy, s1 = p1.xy / p1.w * 0.5 * pc.light_dir.xy;
    vec2 s2 = p2.xy / p2.w * 0.5 * pc.light_dir.xy, s3 = p3.xy / p3.w * 0.5 * pc.light_dir.xy;
    elem_px = tria ? max(length(s0 - s1), max(length(s1 - s2), length(s2 - s0)))
                   : max(length(s0 - s2), length(s1 - s3));
  }
  // Glyphs have a size in pixels (issue #13): an element smaller on screen than light_dir.w
  // pixels gets the glyph of an element that size, drawn about its centre, at most twice its
  // own size (it may reach over its neighbours; on a dense mesh not over all of them).
  float grow = clamp(pc.light_dir.w / max(elem_px, 1e-3), 1.0, 2.0);
  if (grow > 1.0) {
    for (uint i = 0u; i < 4u; ++i) c[i] = centre + (c[i] - centre) * grow;
    elem_px *= grow;
  }
  // Glyph lines no wider than a quarter of the element on screen: on a dense far-away mesh the
  // glyphs must not paint over the elements they flag.
  float width = clamp(0.25 * elem_px, 1.0, pc.light_dir.z);
  if (crit == kWarpage || crit == kVerdictWarpage) {
    bool d13 = (shell_quality[g.x].z & MW_SHAPE_WARP_DIAGONAL_13) != 0u;
    gl_Position = thick_segment(d13 ? c[1] : c[0], d13 ? c[3] : c[2], k, 1.5 * width);
  } else if (crit == kMinEdge || crit == kTimeStep || crit == kAspect || crit == kVerdictAspect) {
    bool shortest = crit == kMinEdge || crit == kTimeStep;
    uint best = 0u;
    float best_len = shortest ? 1e30 : -1.0;
    for (uint i = 0u; i < m; ++i) {
      float l = length(c[(i + 1u) % m] - c[i]);
      if (shortest ? l < best_len : l > best_len) { best_len = l; best = i; }
    }
    // Pulled towards the centre so the glyph stays on its own element, not its neighbour's edge.
    float inset = shortest ? 0.12 : 0.3;
    vec3 a = mix(c[best], centre, inset), e = mix(c[(best + 1u) % m], centre, inset);
    gl_Position = thick_segment(a, e, k, width);
  } else if (crit == kQuadMin || crit == kQuadMax || crit == kTriaMin || crit == kTriaMax) {
    bool smallest = crit == kQuadMin || crit == kTriaMin;
    uint best = 0u;
    float best_angle = smallest ? 1e30 : -1.0;
    for (uint i = 0u; i < m; ++i) {
      float a = corner_angle(c, m, i);
      if (smallest ? a < best_angle : a > best_angle) { best_angle = a; best = i; }
    }
    vec3 corner = mix(c[best], centre, 0.06);
    vec3 w[3] = vec3[3](corner, mix(corner, c[(best + 1u) % m], 0.35), mix(corner, c[(best + m - 1u) % m], 0.35));
    gl_Position = pc.view_proj * vec4(k < 3u ? w[k] : corner, 1.0);  // 2nd triangle degenerate
  } else if (crit == kSkew || crit == kVerdictSkew) {
    vec3 a = tria ? c[2] : 0.5 * (c[0] + c[1]);
    vec3 e = tria ? 0.5 * (c[0] + c[1]) : 0.5 * (c[2] + c[3]);
    gl_Position = thick_segment(mix(a, centre, 0.2), mix(e, centre, 0.2), k, width);
  } else if (crit == kCluster) {
    vec3 w[3] = vec3[3](mix(c[0], centre, 0.45), mix(c[1], centre, 0.45), mix(c[2], centre, 0.45));
    gl_Position = pc.view_proj * vec4(k < 3u ? w[k] : w[0], 1.0);
  } else {
    // At least about 4 pixels from the centre to a tip, up to 45 % of the way to the edge.
    float reach = clamp(4.0 / max(0.35 * elem_px, 1e-3), 0.22, 0.45);
    vec3 u = reach * (0.5 * (c[0] + c[1]) - centre), v = reach * (0.5 * (c[1] + c[2]) - centre);
    vec3 w[6] = vec3[6](centre + u, centre + v, centre - u, centre + u, centre - u, centre - v);
    gl_Position = pc.view_proj * vec4(w[k], 1.0);
  }
}
