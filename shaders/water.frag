#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Water: the Fresnel-weighted mix of the reflected environment colour and the
// refracted background (the camera image looked up at this pixel's screen
// position offset by the view-space normal), plus a Blinn-Phong highlight.
// The Fresnel weight, environment colour and offset come per vertex
// (water.vert); the highlight, too sharp to interpolate, and the lookup are
// per pixel.
layout(location = 0) in vec4 v_world_offset_x;
layout(location = 1) in vec4 v_normal_offset_y;
layout(location = 2) in vec4 v_reflection;
layout(location = 0) out vec4 out_color;

// x^180 by multiplication: llvmpipe evaluates pow() as exp2(y * log2(x)), two
// polynomial approximations per pixel; the product is exact and cheaper.
float pow180(float x) {
  float x4 = (x * x) * (x * x), x16 = (x4 * x4) * (x4 * x4), x32 = x16 * x16, x128 = (x32 * x32) * (x32 * x32);
  return x128 * x32 * x16 * x4;
}

void main() {
  vec3 n = normalize(v_normal_offset_y.xyz);  // front faces only: the pipeline culls back faces
  vec3 v = normalize(frame.camera_pos_world.xyz - v_world_offset_x.xyz);
  vec3 h = normalize(frame.light_dir_world.xyz + v);
  float specular = pow180(max(dot(n, h), 0.0));
  vec2 uv = gl_FragCoord.xy / frame.params.yz + vec2(v_world_offset_x.w, v_normal_offset_y.w);
  vec3 refracted = texture(background_tex, uv).rgb * frame.water_tint.rgb;
  out_color = vec4(v_reflection.a * refracted + v_reflection.rgb + vec3(specular), 1.0);
}
