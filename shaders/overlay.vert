#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// The status overlay: a quad (triangle strip) over draw.rect, showing the
// part of the overlay texture the text occupies (draw.color.xy of it).
layout(location = 0) out vec2 v_uv;
void main() {
  vec2 t = vec2(gl_VertexIndex & 1, (gl_VertexIndex >> 1) & 1);
  v_uv = t * draw.color.xy;
  gl_Position = vec4(mix(draw.rect.xy, draw.rect.zw, t), 0.0, 1.0);
}
