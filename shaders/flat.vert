#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Positions only: tank walls, wireframes, marker axes.
layout(location = 0) in vec3 in_position;
void main() {
  gl_Position = frame.clip_from_world * (draw.world_from_model * vec4(in_position, 1.0));
}
