#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// The camera image, one texel per pixel: the render target always has the
// calibration's size, so this is an exact copy (no filtering).
layout(location = 0) out vec4 out_color;
void main() {
  out_color = vec4(texelFetch(background_tex, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
}
