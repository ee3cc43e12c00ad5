#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Water, the terms that vary slowly over the surface, per vertex: the
// Schlick-Fresnel weight F = F0 + (1 - F0)(1 - n.v)^5, the environment colour
// along the reflected ray (a sky gradient from horizon to zenith by r_z, world
// z up) and the refraction offset (the view-space normal's xy, linear in n).
// A CPU rasteriser runs the fragment shader for every 4x4 block a triangle
// touches, ~10 times per visible pixel for a liquid of pixel-sized triangles,
// so what need not be per pixel is not. The highlight (exponent 180) and the
// background lookup stay per pixel: see water.frag.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
// Three vec4 varyings (the offset rides in the w of the first two): the
// rasteriser sets up and interpolates whole slots, so four were slower.
layout(location = 0) out vec4 v_world_offset_x;   // xyz: world position, w: refraction offset x
layout(location = 1) out vec4 v_normal_offset_y;  // xyz: world normal, w: refraction offset y
layout(location = 2) out vec4 v_reflection;       // rgb: F * environment colour, a: 1 - F (the refracted share)

float pow5(float x) {
  float x2 = x * x;
  return x2 * x2 * x;
}

void main() {
  vec4 world = draw.world_from_model * vec4(in_position, 1.0);
  vec3 n = normalize(mat3(draw.world_from_model) * in_normal);  // rigid transforms only
  vec3 v = normalize(frame.camera_pos_world.xyz - world.xyz);
  float f0 = frame.water_tint.a;
  float fresnel = f0 + (1.0 - f0) * pow5(1.0 - clamp(dot(n, v), 0.0, 1.0));
  vec3 r = reflect(-v, n);
  vec3 env = mix(frame.env_horizon.rgb, frame.env_zenith.rgb, clamp(r.z, 0.0, 1.0));
  vec2 offset = (mat3(frame.view_from_world) * n).xy * frame.params.x;
  v_world_offset_x = vec4(world.xyz, offset.x);
  v_normal_offset_y = vec4(n, offset.y);
  v_reflection = vec4(fresnel * env, 1.0 - fresnel);
  gl_Position = frame.clip_from_world * world;
}
