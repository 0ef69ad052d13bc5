#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, set = 0, binding = MW_BINDING_SHELL_PART) readonly buffer ShellPart { uint shell_part[]; };
layout(std430, set = 0, binding = MW_BINDING_PART_COLOR) readonly buffer PartColor { vec4 part_color[]; };
layout(std430, set = 0, binding = MW_BINDING_FIELD) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = MW_BINDING_LOD_TRI_SHELL) readonly buffer LodTriShell { uint lod_tri_shell[]; };
layout(std430, set = 0, binding = MW_BINDING_LOD_TRI_FIELD) readonly buffer LodTriField { float lod_tri_field[]; };
layout(set = 0, binding = MW_BINDING_COLORMAP) uniform sampler1D colormap;
layout(push_constant) uniform Push { DrawPush pc; };

layout(location = 0) in vec3 in_world;
layout(location = 2) in float in_value;
layout(location = 0) out vec4 out_color;
layout(location = 1) out uint out_id;

void main() {
  // MW_VERTS_PER_SHELL_FILL: two triangles a shell; a level of detail names each triangle's shell.
  bool lod = (pc.field_kind & MW_FIELD_LOD) != 0u;
  bool named = (pc.field_kind & (MW_FIELD_LOD | MW_FIELD_NAMED_TRIS)) != 0u;
  uint in_shell = named ? lod_tri_shell[gl_PrimitiveID] : uint(gl_PrimitiveID) >> 1;
  // Facet normal from screen-space derivatives: shells are flat per triangle, and this needs no
  // normal buffer. Two-sided: the normal is turned towards the viewer.
  vec3 n = normalize(cross(dFdx(in_world), dFdy(in_world)));
  vec3 to_eye = pc.eye.w > 0.5 ? normalize(pc.eye.xyz - in_world) : -pc.view_dir.xyz;
  if (dot(n, to_eye) < 0.0) n = -n;
  float diffuse = max(dot(n, pc.light_dir.xyz), 0.0);
  vec3 base;
  if ((pc.field_kind & 0xFFu) == MW_FIELD_NONE) {
    base = part_color[shell_part[in_shell]].rgb;
  } else {
    // Colour through the 1D colour-map texture (paper, section 4.2): range -> [0, 1], texel
    // centres at the ends so the first and last texels are reached exactly.
    // A level of detail shows a shell field by the worst value of the shells around the
    // triangle's clusters, so a far view never hides a bad shell behind a good neighbour.
    uint worst = (pc.field_kind & MW_FIELD_LOW_WORSE) != 0u ? 1u : 0u;
    float shell_value = lod ? lod_tri_field[2u * uint(gl_PrimitiveID) + worst] : field[in_shell];
    float v = (pc.field_kind & 0xFFu) == MW_FIELD_SHELL ? shell_value : in_value;
    if (v < pc.threshold) {
      if ((pc.field_kind & MW_FIELD_HIDE_BELOW) != 0u) discard;
      base = vec3(0.82, 0.82, 0.84);  // transparent colour map: the plain surface
    } else if ((pc.field_kind & MW_FIELD_ALERT_MARKED) != 0u && v >= MW_ALERT_MIN_VALUE) {
      // The paper's "alerting texture": diagonal stripes in screen space, unlit, so the region
      // reads at any light and is told from every colour of the map.
      bool stripe = (int(floor((gl_FragCoord.x + gl_FragCoord.y) / MW_ALERT_STRIPE_PIXELS)) & 1) == 0;
      out_color = vec4(stripe ? vec3(MW_ALERT_RGB_A) : vec3(MW_ALERT_RGB_B), 1.0);
      out_id = in_shell + 1u;
      return;
    } else {
      float t = clamp((v - pc.light_dir.w) / max(pc.view_dir.w - pc.light_dir.w, 1e-30), 0.0, 1.0);
      float n = float(MW_COLORMAP_TEXELS);
      base = texture(colormap, (0.5 + t * (n - 1.0)) / n).rgb;
    }
  }
  out_color = vec4(base * (0.25 + 0.75 * diffuse), 1.0);
  out_id = in_shell + 1u;  // 0 = nothing
}
