// The data the CPU hands the shaders, laid out as shaders/common.glsl declares
// it (std140 uniform block, push constants). Matrices are column-major floats,
// as Eigen stores them.
#pragma once

#include <cstddef>

namespace arfluid::render {

struct FrameUniforms {
  float clip_from_world[16];
  float view_from_world[16];
  float camera_pos_world[4];
  float light_dir_world[4];
  float env_zenith[4];
  float env_horizon[4];
  float water_tint[4];  // rgb tint, a = F0
  float params[4];      // refraction scale, viewport width, viewport height, 0 (spare)
};
static_assert(sizeof(FrameUniforms) == 2 * 64 + 6 * 16, "must match FrameUniforms in shaders/common.glsl");

struct DrawPush {
  float world_from_model[16];
  float color[4];
  float rect[4];
};
static_assert(sizeof(DrawPush) == 96, "must match DrawPush in shaders/common.glsl (and stay within 128 bytes)");

}  // namespace arfluid::render
