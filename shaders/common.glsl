// Interface shared by every shader of the renderer: the per-frame uniform
// block (set 0, binding 0), the two textures, and the per-draw push constants.
// Must match FrameUniforms / DrawPush in src/render/gpu_layout.hpp.

layout(set = 0, binding = 0) uniform FrameUniforms {
  mat4 clip_from_world;   // projection (from the calibration) * view (inverse T_world_camera)
  mat4 view_from_world;   // OpenCV camera frame from world
  vec4 camera_pos_world;  // xyz: camera centre in world
  vec4 light_dir_world;   // xyz: unit direction towards the light
  vec4 env_zenith;        // environment colour straight up (+z world)
  vec4 env_horizon;       // environment colour at the horizon
  vec4 water_tint;        // rgb: absorption tint of refracted light; a: F0 of water
  vec4 params;            // x: refraction offset scale, y: viewport width, z: viewport height, w: 0 (spare)
} frame;

layout(set = 0, binding = 1) uniform sampler2D background_tex;
layout(set = 0, binding = 2) uniform sampler2D overlay_tex;

layout(push_constant) uniform DrawPush {
  mat4 world_from_model;
  vec4 color;  // solids and lines: rgba
  vec4 rect;   // overlay: x0, y0, x1, y1 in normalised device coordinates
} draw;
