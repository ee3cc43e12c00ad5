#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Water: Schlick-Fresnel mix of the reflected environment colour and the
// refracted background (the camera image looked up at a screen position
// offset by the view-space normal), plus a Blinn-Phong highlight.
layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

// Powers by multiplication: a CPU rasteriser (llvmpipe) evaluates pow() as
// exp2(y * log2(x)), two polynomial approximations per pixel; these are exact
// and cheaper. 180 is the highlight's Blinn-Phong exponent (README: Water).
float pow5(float x) {
  float x2 = x * x;
  return x2 * x2 * x;
}
float pow180(float x) {
  float x4 = (x * x) * (x * x), x16 = (x4 * x4) * (x4 * x4), x32 = x16 * x16, x128 = (x32 * x32) * (x32 * x32);
  return x128 * x32 * x16 * x4;
}

void main() {
  vec3 n = normalize(v_normal);  // front faces only: the pipeline culls back faces
  vec3 v = normalize(frame.camera_pos_world.xyz - v_world);
  float cos_theta = clamp(dot(n, v), 0.0, 1.0);
  float f0 = frame.water_tint.a;
  float fresnel = f0 + (1.0 - f0) * pow5(1.0 - cos_theta);

  vec3 r = reflect(-v, n);
  vec3 env = mix(frame.env_horizon.rgb, frame.env_zenith.rgb, clamp(r.z, 0.0, 1.0));

  vec3 n_view = mat3(frame.view_from_world) * n;
  vec2 viewport = frame.params.yz;
  vec2 uv = gl_FragCoord.xy / viewport + n_view.xy * frame.params.x;
  vec3 refracted = texture(background_tex, uv).rgb * frame.water_tint.rgb;

  vec3 h = normalize(frame.light_dir_world.xyz + v);
  float specular = pow180(max(dot(n, h), 0.0));
  out_color = vec4(mix(refracted, env, fresnel) + vec3(specular), 1.0);
}
