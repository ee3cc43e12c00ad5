#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// White text (coverage in the overlay texture's red channel) on a dim panel.
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() {
  float text = texture(overlay_tex, v_uv).r;
  out_color = vec4(vec3(text), mix(0.55, 1.0, text));
}
