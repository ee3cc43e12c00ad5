#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Water: Schlick-Fresnel mix of the reflected environment colour and the
// refracted background (the camera image looked up at a screen position
// offset by the view-space normal), plus a Blinn-Phong highlight.
layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;
void main() {
  vec3 n = normalize(v_normal);  // front faces only: the pipeline culls back faces
  vec3 v = normalize(frame.camera_pos_world.xyz - v_world);
  float cos_theta = clamp(dot(n, v), 0.0, 1.0);
  float f0 = frame.water_tint.a;
  float fresnel = f0 + (1.0 - f0) * pow(1.0 - cos_theta, 5.0);

  vec3 r = reflect(-v, n);
  vec3 env = mix(frame.env_horizon.rgb, frame.env_zenith.rgb, clamp(r.z, 0.0, 1.0));

  vec3 n_view = mat3(frame.view_from_world) * n;
  vec2 viewport = frame.params.yz;
  vec2 uv = gl_FragCoord.xy / viewport + n_view.xy * frame.params.x;
  vec3 refracted = texture(background_tex, uv).rgb * frame.water_tint.rgb;

  vec3 h = normalize(frame.light_dir_world.xyz + v);
  float specular = pow(max(dot(n, h), 0.0), frame.params.w);
  out_color = vec4(mix(refracted, env, fresnel) + vec3(specular), 1.0);
}
