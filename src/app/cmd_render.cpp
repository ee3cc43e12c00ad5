// `arfluid render`: one frame of the AR view, for checking registration and
// looks without the live pipeline.
//
//   arfluid render --mesh M.ply --calib F --cam-pose tx,ty,tz,qw,qx,qy,qz
//                  --background IMG|synthetic --out OUT.png [--markers F]
//                  [--tank x0,y0,z0,x1,y1,z1] [--axes] [--overlay TEXT]
//                  [--window [--frames N] [--vsync on|off]] [--validate]
//
// `--cam-pose` is T_world_camera (docs/design.md), the mesh is in world
// coordinates, the background must have the calibration's size;
// `--background synthetic` draws it: the synthetic camera's picture of the
// world board (--markers) seen from --cam-pose through --calib. With
// `--window` the frame is also shown (N frames, or until the window is
// closed); with no display that is said once and the frame is still written.
// Bad input: one line naming the file or option and the fault, exit 2, and
// OUT.png is left as it was.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "capture/calibration.hpp"
#include "capture/markers.hpp"
#include "capture/synthetic_camera.hpp"
#include "mesh/ply.hpp"
#include "render/frame_writer.hpp"
#include "render/renderer.hpp"
#include "render/window.hpp"
#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"
#include "runtime/pose.hpp"
#include "runtime/time.hpp"

namespace arfluid::app {
namespace {

struct RenderOptions {
  std::string mesh, calib, cam_pose, background, out, markers, tank, overlay, vsync = "on";
  bool axes = false, window = false, validate = false;
  int frames = 0;
};

std::vector<double> parse_numbers(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw InputError(option, as_typed(item) + " is not a finite number (in " + as_typed(text) + ")");
    }
  }
  if (values.size() != count)
    throw InputError(option, "needs " + std::to_string(count) + " comma-separated numbers, got " +
                                 std::to_string(values.size()) + " (" + as_typed(text) + ")");
  return values;
}

Pose parse_cam_pose(const std::string& text) {
  const auto v = parse_numbers("--cam-pose", text, 7);
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (std::abs(norm - 1.0) > 1e-2)
    throw InputError("--cam-pose", "quaternion qw,qx,qy,qz must have unit norm, has " + std::to_string(norm));
  return make_pose(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
}

int run_render(const RenderOptions& o) {
  // Everything is read and checked before anything is rendered or written.
  render::check_image_path(o.out);
  const capture::CameraCalibration calib = capture::load_calibration(o.calib);
  const Pose T_world_camera = parse_cam_pose(o.cam_pose);
  cv::Mat background;
  if (o.background == "synthetic") {
    const capture::MarkerLayout layout =
        o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
    const capture::SyntheticCamera camera(calib, layout, capture::SyntheticScript{}, capture::SyntheticOptions{});
    background = camera.render(T_world_camera, nullptr, 0);
  } else {
    if (!o.markers.empty()) throw InputError("--markers", "applies only to --background synthetic");
    check_input_file(o.background, "background image");
    background = cv::imread(o.background, cv::IMREAD_COLOR);
    if (background.empty()) throw InputError(o.background, "missing or not a readable image");
    capture::check_image_size(calib, background.cols, background.rows, o.background);
  }
  const mesh::Mesh liquid = mesh::read_ply(o.mesh);
  std::optional<render::Tank> tank;
  if (!o.tank.empty()) {
    const auto t = parse_numbers("--tank", o.tank, 6);
    tank = render::Tank{Eigen::Vector3d(t[0], t[1], t[2]).cast<float>(), Eigen::Vector3d(t[3], t[4], t[5]).cast<float>()};
    if (!(tank->max.array() > tank->min.array()).all()) throw InputError("--tank", "max must exceed min on every axis");
  }
  if (o.vsync != "on" && o.vsync != "off") throw InputError("--vsync", "must be on or off, not '" + o.vsync + "'");

  std::unique_ptr<render::Window> window;
  if (o.window) {
    try {
      window = std::make_unique<render::Window>(calib.image_width, calib.image_height, "arfluid render");
    } catch (const render::WindowUnavailable& e) {
      std::fprintf(stderr, "arfluid: render: %s; rendering offscreen only\n", e.what());
    }
  }
  render::RendererConfig cfg;
  cfg.vsync = o.vsync == "on";
  if (o.validate) cfg.validation = render::Validation::kRequired;
  render::Renderer renderer(calib, cfg, window.get());

  const Pose world_axes = Pose::Identity();
  render::FrameInputs in;
  in.background = &background;
  in.T_world_camera = T_world_camera;
  in.liquid = {liquid.positions, liquid.normals, liquid.indices};
  in.tank = tank;
  if (o.axes) in.axes = {&world_axes, 1};
  std::string overlay = o.overlay;
  for (std::size_t at; (at = overlay.find("\\n")) != std::string::npos;) overlay.replace(at, 2, "\n");
  in.overlay = overlay;

  const std::int64_t t0_ns = now_ns();
  renderer.render(in);
  cv::Mat frame;
  renderer.read_frame(frame);
  const std::int64_t t1_ns = now_ns();
  render::write_image_atomically(o.out, frame);
  std::printf("render: %zu triangles over %s -> %s (%dx%d, %.1f ms, device %s)\n", liquid.indices.size() / 3,
              o.background.c_str(), o.out.c_str(), frame.cols, frame.rows, ns_to_s(t1_ns - t0_ns) * 1e3,
              renderer.context().properties().deviceName);

  if (window) {
    for (int i = 1; (o.frames <= 0 || i < o.frames) && !window->should_close(); ++i) {
      window->poll_events();
      renderer.render(in);
    }
    renderer.finish();
  }
  const auto stats = renderer.stats();
  if (stats.validation_messages > 0) {
    std::fprintf(stderr, "arfluid: render: %llu Vulkan validation message(s)\n",
                 static_cast<unsigned long long>(stats.validation_messages));
    return 1;
  }
  return 0;
}

}  // namespace

void register_render(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render one AR frame: mesh over a camera image, to a PNG");
  cmd->add_option("--mesh", o->mesh, "Liquid surface (PLY, world coordinates)")->required()->check(non_empty_path());
  cmd->add_option("--calib", o->calib, "Camera calibration (OpenCV YAML/JSON)")->required()->check(non_empty_path());
  cmd->add_option("--cam-pose", o->cam_pose, "T_world_camera as tx,ty,tz,qw,qx,qy,qz (metres, unit quaternion)")
      ->required();
  cmd->add_option("--background", o->background,
                  "Camera image, the calibration's size; 'synthetic': the synthetic camera's view of the world board "
                  "from --cam-pose")
      ->required();
  cmd->add_option("--out", o->out, "Output image (PNG)")->required()->check(non_empty_path());
  cmd->add_option("--markers", o->markers,
                  "With --background synthetic: markers file of the board drawn (default: the layout of "
                  "calib/markers.yaml)");
  cmd->add_option("--tank", o->tank, "Tank box x0,y0,z0,x1,y1,z1 (world, metres; default: none drawn)");
  cmd->add_flag("--axes", o->axes, "Draw the world axes (x red, y green, z blue, 5 cm)");
  cmd->add_option("--overlay", o->overlay, "Status text drawn in the top-left corner ('\\n' breaks lines; default: none)");
  CLI::Option* window =
      cmd->add_flag("--window", o->window, "Also show the frame in a window (falls back to offscreen without a display)");
  cmd->add_option("--frames", o->frames, "With --window: frames to show (0: until the window is closed)")
      ->capture_default_str()
      ->check(integer_in(0, 1'000'000'000))
      ->needs(window);
  cmd->add_option("--vsync", o->vsync, "With --window: on or off")->capture_default_str()->needs(window);
  cmd->add_flag("--validate", o->validate, "Require the Vulkan validation layer; fail on any message");
  cmd->callback([o, &run] { run = [o] { return run_render(*o); }; });
}

}  // namespace arfluid::app
