#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Solids: two-sided Lambert with an ambient term and a faint Blinn-Phong
// highlight, in the draw colour.
layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 l = frame.light_dir_world.xyz;
  vec3 v = normalize(frame.camera_pos_world.xyz - v_world);
  float diffuse = max(dot(n, l), 0.0);
  float specular = 0.25 * pow(max(dot(n, normalize(l + v)), 0.0), 40.0);
  out_color = vec4(draw.color.rgb * (0.35 + 0.65 * diffuse) + vec3(specular), draw.color.a);
}
