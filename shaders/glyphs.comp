#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

// One invocation per shell: appends one glyph per criterion bit set in its failure or warning
// mask and bumps the indirect vertex count, so the CPU never builds glyph vertices (issue #5;
// paper, section 3.1). The dispatch passes the shell count in pc.edge_rgba. Under a level of
// detail (engine/lod.h) one invocation per cluster writes the cluster's marker instead.
layout(local_size_x = MW_GLYPH_WORKGROUP) in;
layout(std430, set = 0, binding = MW_BINDING_SHELL_QUALITY) readonly buffer Quality { uvec4 shell_quality[]; };
layout(std430, set = 0, binding = MW_BINDING_GLYPHS) writeonly buffer Glyphs { uvec2 glyphs[]; };
layout(std430, set = 0, binding = MW_BINDING_GLYPH_DRAW) buffer Draw { uint vertex_count; uint instance_count; uint first_vertex; uint first_instance; };
layout(push_constant) uniform Push { DrawPush pc; };

void main() {
  uint e = MW_LINEAR_ID(MW_GLYPH_WORKGROUP);
  if (e >= pc.edge_rgba) return;
  if (pc.mode == MW_MODE_GLYPH_LOD) {
    // Level of detail: e is a cluster; the bound "quality" buffer holds per cluster (flagged
    // shells, shells, any failure, 0). One marker per flagged cluster: (cluster, failure |
    // share of flagged shells in 1/255 << 8).
    uvec4 t = shell_quality[e];
    if (t.x == 0u) return;
    uint share = min(255u, uint(round(255.0 * float(t.x) / float(max(t.y, 1u)))));
    uint slot = atomicAdd(vertex_count, MW_VERTS_PER_MARKER) / MW_VERTS_PER_MARKER;
    glyphs[slot] = uvec2(e, t.z | (share << 8));
    return;
  }
  uvec4 q = shell_quality[e];
  uint any = q.x | q.y;
  if (any == 0u) return;
  uint slot = atomicAdd(vertex_count, uint(bitCount(any)) * MW_VERTS_PER_GLYPH) / MW_VERTS_PER_GLYPH;
  while (any != 0u) {
    uint c = uint(findLSB(any));
    any &= any - 1u;
    glyphs[slot++] = uvec2(e, c | (((q.x >> c) & 1u) << 8));
  }
}
