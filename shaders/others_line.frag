#version 450
#extension GL_GOOGLE_include_directive : require
#include "others_shared.h"

layout(location = 0) flat in vec4 in_color;
layout(location = 0) out vec4 out_color;

void main() { out_color = in_color; }
