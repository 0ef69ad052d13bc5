#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(location = 0) flat in vec4 in_color;
layout(location = 1) in vec2 in_offset;
layout(location = 0) out vec4 out_color;

// A round dot with a dark rim, so a mass reads on a surface of its own colour.
void main() {
  float r = length(in_offset);
  if (r > 1.0) discard;
  out_color = vec4(r > 0.7 ? in_color.rgb * 0.35 : in_color.rgb, 1.0);
}
