#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Indexed triangle meshes with per-vertex normals (liquid and solids).
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
void main() {
  vec4 world = draw.world_from_model * vec4(in_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(draw.world_from_model) * in_normal;  // rigid transforms only
  gl_Position = frame.clip_from_world * world;
}
