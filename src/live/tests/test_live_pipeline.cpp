// The live pipeline end to end on the synthetic camera, whose truth is known:
// lavapipe (or any Vulkan device), CPU simulation, offscreen.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "capture/synthetic_camera.hpp"
#include "live/live_pipeline.hpp"
#include "render/projection.hpp"
#include "runtime/errors.hpp"
#include "sim/scene_file.hpp"
#include "sim/simulation.hpp"

namespace arfluid::live {
namespace {

std::string source_dir() {
  const char* d = std::getenv("ARFLUID_SOURCE_DIR");
  return d != nullptr ? d : ARFLUID_TEST_SOURCE_DIR;
}

LiveOptions options_for(const capture::CameraCalibration& calib) {
  LiveOptions o;
  o.calib = calib;
  o.markers = capture::default_marker_layout();
  o.scene_name = source_dir() + "/calib/scenes/tank_ball.yaml";
  o.scene = sim::load_scene(o.scene_name);
  return o;
}

std::unique_ptr<capture::SyntheticCamera> synthetic(const capture::CameraCalibration& calib,
                                                    const capture::SyntheticScript& script, std::int64_t frames) {
  capture::SyntheticOptions so;
  so.frames = frames;
  return std::make_unique<capture::SyntheticCamera>(calib, capture::default_marker_layout(), script, so);
}

// Keeps what the tests judge: every record, and a check run on each frame.
class Collect final : public FrameSink {
 public:
  using Check = std::function<void(const FrameRecord&, const cv::Mat& camera, const cv::Mat& rendered)>;
  explicit Collect(Check check = {}, bool images = true) : check_(std::move(check)), images_(images) {}
  bool wants_image() const override { return images_; }
  void on_frame(const FrameRecord& r, const cv::Mat& camera, const cv::Mat* rendered) override {
    records.push_back(r);
    if (rendered != nullptr) {
      hashes.push_back(cv::sum(*rendered)[0] + 3.0 * cv::sum(*rendered)[1] + 7.0 * cv::sum(*rendered)[2]);
      if (check_) check_(r, camera, *rendered);
    }
  }
  std::vector<FrameRecord> records;
  std::vector<double> hashes;

 private:
  Check check_;
  bool images_;
};

// Runs until the source has ended and every frame is accounted for.
LiveReport run_to_end(LivePipeline& p, double timeout_s = 120) {
  p.start();
  const std::int64_t give_up = now_ns() + s_to_ns(timeout_s);
  while (!p.finished() && !p.failed() && now_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  p.stop();
  p.rethrow_if_failed();
  return p.report();
}

Eigen::Vector2d pixel(const Eigen::Matrix4f& clip_from_camera, const Pose& T_world_camera, const Eigen::Vector3d& p,
                      const capture::CameraCalibration& c) {
  const Eigen::Matrix4f clip_from_world = clip_from_camera * render::camera_from_world(T_world_camera);
  return render::project_to_pixel(clip_from_world, p, c.image_width, c.image_height).head<2>();
}

std::vector<Eigen::Vector3d> tank_corners(const sim::SceneDesc& s) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 8; ++i) {
    out.emplace_back(i & 1 ? s.container.max.x() : s.container.min.x(), i & 2 ? s.container.max.y() : s.container.min.y(),
                     i & 4 ? s.container.max.z() : s.container.min.z());
  }
  return out;
}

long rss_kib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

// 10 s at 30 fps, lock-step: every frame rendered, registered to within 3 px of
// the truth, the camera image untouched away from the virtual content, no
// particle inside a solid, no NaN.
TEST(LivePipeline, SyntheticTenSecondsEveryFrameRegisteredToTruth) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  LiveOptions o = options_for(calib);
  const sim::SceneDesc scene = o.scene;
  const Eigen::Matrix4f clip = render::clip_from_camera(calib, o.renderer.depth);
  const Pose T_tool_ball = make_pose(scene.solids[0].position.cast<double>(), scene.solids[0].rotation.cast<double>());
  // Registration error in pixels per frame: the tank's base (on the board),
  // its top (15 cm above it, where a tilt error of the board's pose shows most)
  // and the ball's centre.
  std::vector<double> base_px, top_px, ball_px;
  long untouched_bad = 0, untouched_checked = 0;
  Collect sink([&](const FrameRecord& r, const cv::Mat& camera, const cv::Mat& rendered) {
    ASSERT_TRUE(r.truth.has_value());
    cv::Mat virtual_mask = cv::Mat::zeros(rendered.size(), CV_8U);
    std::vector<cv::Point> hull_points;
    double base = 0, top = 0;
    for (const Eigen::Vector3d& c : tank_corners(scene)) {
      const Eigen::Vector2d drawn = pixel(clip, r.T_world_camera, c, calib);
      const Eigen::Vector2d truth = pixel(clip, r.truth->T_world_camera, c, calib);
      (c.z() == scene.container.min.z() ? base : top) =
          std::max(c.z() == scene.container.min.z() ? base : top, (drawn - truth).norm());
      hull_points.emplace_back(static_cast<int>(std::lround(drawn.x())), static_cast<int>(std::lround(drawn.y())));
    }
    base_px.push_back(base);
    top_px.push_back(top);
    std::vector<cv::Point> hull;
    cv::convexHull(hull_points, hull);
    cv::fillConvexPoly(virtual_mask, hull, 255);
    // The tool's ball: where the sim had it, against the true tool pose of this frame.
    for (const sim::Solid& s : r.solids) {
      const Eigen::Vector3d centre = s.t_world_solid.cast<double>();
      const Eigen::Vector2d drawn = pixel(clip, r.T_world_camera, centre, calib);
      if (r.truth->tool_visible) {
        const Eigen::Vector3d true_centre = (r.truth->T_world_tool * T_tool_ball).translation();
        ball_px.push_back((drawn - pixel(clip, r.truth->T_world_camera, true_centre, calib)).norm());
      }
      const double radius_px = calib.fx() * s.radius / (r.T_world_camera.inverse() * centre).z();
      cv::circle(virtual_mask, cv::Point(static_cast<int>(drawn.x()), static_cast<int>(drawn.y())),
                 static_cast<int>(radius_px) + 4, 255, cv::FILLED);
    }
    // Away from all virtual content (with a margin for antialiasing), the camera's pixels.
    cv::dilate(virtual_mask, virtual_mask, cv::Mat::ones(9, 9, CV_8U));
    cv::Mat diff;
    cv::absdiff(rendered, camera, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    cv::Mat outside;
    cv::bitwise_not(virtual_mask, outside);
    untouched_checked += cv::countNonZero(outside);
    cv::Mat bad = (diff > 1) & outside;
    untouched_bad += cv::countNonZero(bad);
    EXPECT_EQ(r.penetrations, 0u) << "frame " << r.frame_id;
    EXPECT_FALSE(r.nan) << "frame " << r.frame_id;
  });
  LivePipeline p(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 300), o, &sink);
  const LiveReport rep = run_to_end(p, 300);

  ASSERT_EQ(sink.records.size(), 300u);
  for (std::size_t i = 0; i < sink.records.size(); ++i) {
    ASSERT_EQ(sink.records[i].frame_id, static_cast<FrameId>(i)) << "every frame, in order";
    ASSERT_EQ(sink.records[i].surface_frame, static_cast<FrameId>(i)) << "lock-step: frame n drawn with frame n's state";
  }
  EXPECT_EQ(rep.captured, 300u);
  EXPECT_EQ(rep.rendered, 300u);
  EXPECT_EQ(rep.unaccounted(), 0u);
  EXPECT_EQ(rep.dropped_capture_pose + rep.dropped_pose_render + rep.samples_dropped, 0u);
  EXPECT_EQ(rep.sim_steps, 1196u) << "frame 299 is at 299/30 s = step 1196 at 120 Hz";
  // Share of frames within 3 px, and the worst frame.
  auto within = [](const std::vector<double>& v) {
    return static_cast<double>(std::count_if(v.begin(), v.end(), [](double e) { return e < 3.0; })) /
           static_cast<double>(v.size());
  };
  auto worst = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  ASSERT_EQ(base_px.size(), 300u);
  ASSERT_GT(ball_px.size(), 280u);
  std::printf("within 3 px: tank base %.1f%% (worst %.2f px), tank top %.1f%% (worst %.2f px), ball %.1f%% (worst %.2f px)\n",
              100 * within(base_px), worst(base_px), 100 * within(top_px), worst(top_px), 100 * within(ball_px),
              worst(ball_px));
  EXPECT_EQ(within(base_px), 1.0) << "the tank's footprint on the board, every frame";
  EXPECT_EQ(within(top_px), 1.0) << "the tank's top, 15 cm above the board, every frame";
  EXPECT_EQ(within(ball_px), 1.0) << "the ball, 6 cm from the tool marker, every frame the tool is seen";
  EXPECT_GT(untouched_checked, 300L * 640 * 480 / 3) << "most of each frame is away from the tank";
  EXPECT_EQ(untouched_bad, 0) << "pixels away from virtual content differ from the camera image";
}

TEST(LivePipeline, SameInputTwiceGivesIdenticalFrames) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  std::vector<double> first;
  for (int run = 0; run < 2; ++run) {
    Collect sink;
    LivePipeline p(synthetic(calib, capture::SyntheticScript::preset("fast", "test"), 60), options_for(calib), &sink);
    run_to_end(p);
    ASSERT_EQ(sink.hashes.size(), 60u);
    if (run == 0) first = sink.hashes;
    else EXPECT_EQ(sink.hashes, first);
  }
}

TEST(LivePipeline, ToolHiddenTwoSecondsIsTakenOutAndComesBack) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  capture::SyntheticScript script = capture::SyntheticScript::preset("default", "test");
  script.tool_hidden_s = {{1.0, 3.0}};
  Collect sink({}, false);
  LivePipeline p(synthetic(calib, script, 120), options_for(calib), &sink);
  const LiveReport rep = run_to_end(p);
  ASSERT_EQ(sink.records.size(), 120u);
  for (const FrameRecord& r : sink.records) {
    const double t = ns_to_s(r.media_ns);
    if (t > 0.2 && t < 1.0) {
      EXPECT_EQ(r.solids.size(), 1u) << "tool in view at " << t;
    } else if (t > 1.0 + 0.5 + 0.05 && t < 3.0) {
      EXPECT_TRUE(r.solids.empty()) << "lost past the timeout: taken out, at " << t;
    } else if (t > 3.1) {
      EXPECT_EQ(r.solids.size(), 1u) << "reacquired by " << t;
    }
    EXPECT_EQ(r.penetrations, 0u) << t;
  }
  EXPECT_EQ(rep.unaccounted(), 0u);
}

// The controls: the next scene, and a reset, mid-run; every frame still drawn with its own state.
TEST(LivePipeline, NextSceneAndResetMidRun) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  LiveOptions o = options_for(calib);
  const std::string other = source_dir() + "/calib/scenes/drop_on_box.yaml";
  o.more_scenes.emplace_back(sim::load_scene(other), other);
  const std::size_t other_particles = sim::Simulation(sim::load_scene(other), other).particle_count();
  LivePipeline* p = nullptr;
  std::vector<std::size_t> triangles;
  Collect sink(
      [&](const FrameRecord& r, const cv::Mat&, const cv::Mat&) {
        if (r.frame_id == 20) p->request_next_scene();
        if (r.frame_id == 40) p->request_reset();
        triangles.push_back(r.triangles);
      },
      true);
  LivePipeline pipeline(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 60), o, &sink);
  p = &pipeline;
  const LiveReport rep = run_to_end(pipeline);
  ASSERT_EQ(sink.records.size(), 60u);
  for (std::size_t i = 0; i < 60; ++i) EXPECT_EQ(sink.records[i].surface_frame, static_cast<FrameId>(i));
  EXPECT_EQ(rep.particles, other_particles) << "the next scene runs";
  EXPECT_EQ(rep.sim_steps, 236u) << "steps go on at the rate across the switch and the reset (frame 59 = step 236)";
  EXPECT_EQ(rep.unaccounted(), 0u);
  EXPECT_FALSE(rep.nan);
}

// A camera that vanishes mid-run (its grab throws, as an unplugged one does):
// with reopen, the run waits, opens it again and goes on with the next ids.
class VanishingSource final : public capture::FrameSource {
 public:
  VanishingSource(std::unique_ptr<capture::FrameSource> inner, int vanish_after)
      : inner_(std::move(inner)), left_(vanish_after) {}
  std::optional<capture::StampedFrame> grab() override {
    if (left_-- == 0) throw InputError("camera 7", "stopped delivering frames");
    return inner_->grab();
  }
  std::string name() const override { return "camera 7"; }
  cv::Size frame_size() const override { return inner_->frame_size(); }
  double fps() const override { return inner_->fps(); }

 private:
  std::unique_ptr<capture::FrameSource> inner_;
  int left_;
};

TEST(LivePipeline, SourceThatVanishesIsReopenedWhenAsked) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  LiveOptions o = options_for(calib);
  int opened = 0;
  o.reopen = [&]() -> std::unique_ptr<capture::FrameSource> {
    ++opened;
    if (opened == 1) throw InputError("camera 7", "no such device");  // not back yet: retried
    return synthetic(calib, capture::SyntheticScript::preset("default", "test"), 40);
  };
  o.reconnect_wait_ns = s_to_ns(0.05);
  Collect sink({}, false);
  LivePipeline p(std::make_unique<VanishingSource>(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 20), 12),
                 o, &sink);
  p.start();
  const std::int64_t give_up = now_ns() + s_to_ns(60);
  while (p.report().rendered < 32 && !p.failed() && now_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  p.stop();
  p.rethrow_if_failed();
  const LiveReport r = p.report();
  EXPECT_EQ(r.reconnects, 1u);
  EXPECT_EQ(opened, 2) << "the first reopen failed and was retried";
  EXPECT_NE(r.last_loss.find("stopped delivering frames"), std::string::npos) << r.last_loss;
  ASSERT_GE(sink.records.size(), 32u);
  for (std::size_t i = 0; i < 32; ++i) EXPECT_EQ(sink.records[i].frame_id, static_cast<FrameId>(i)) << "ids go on";
  EXPECT_GT(sink.records[12].media_ns, sink.records[11].media_ns) << "media time goes on";
  EXPECT_EQ(r.unaccounted(), 0u);
}

TEST(LivePipeline, SourceThatEndsMidRunStopsCleanly) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  Collect sink({}, false);
  LivePipeline p(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 17), options_for(calib), &sink);
  const LiveReport rep = run_to_end(p);
  EXPECT_TRUE(rep.source_ended);
  EXPECT_NE(rep.end_reason.find("end of script"), std::string::npos) << rep.end_reason;
  EXPECT_EQ(rep.captured, 17u);
  EXPECT_EQ(rep.rendered, 17u);
  EXPECT_EQ(sink.records.size(), 17u);
}

// Real time, with the renderer stalled for 500 ms: frames are dropped at a
// named queue and counted, the pipeline keeps going, memory stays flat.
TEST(LivePipeline, RealTimeRendererStallDropsAndCountsFramesAndKeepsRunning) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  LiveOptions o = options_for(calib);
  o.realtime = true;
  o.hooks.render = [](FrameId id) {
    if (id == 30) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  };
  long rss_at_60 = 0, rss_end = 0;
  Collect sink(
      [&](const FrameRecord& r, const cv::Mat&, const cv::Mat&) {
        if (r.frame_id >= 60 && rss_at_60 == 0) rss_at_60 = rss_kib();
        rss_end = rss_kib();
      },
      true);
  LivePipeline p(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 150), o, &sink);
  const LiveReport rep = run_to_end(p, 60);
  EXPECT_EQ(rep.captured + rep.camera_dropped, 150u);
  EXPECT_GT(rep.dropped_capture_pose + rep.dropped_pose_render + rep.camera_dropped, 0u)
      << "a 500 ms stall at 30 fps must drop frames";
  EXPECT_EQ(rep.unaccounted(), 0u) << "every frame rendered or counted as dropped";
  EXPECT_GT(rep.rendered, 100u);
  for (std::size_t i = 1; i < sink.records.size(); ++i) EXPECT_GT(sink.records[i].frame_id, sink.records[i - 1].frame_id);
  EXPECT_GT(rep.sim_steps, 500u) << "the simulation kept its rate while the renderer stalled";
  ASSERT_GT(rss_at_60, 0);
  EXPECT_LT(static_cast<double>(rss_end), 1.05 * static_cast<double>(rss_at_60)) << "memory flat after warm-up";
}

// Real time with the surface built on the mesh thread (as a CUDA simulation
// does by default), through a scene switch and a reset and a mesh stalled
// longer than a camera frame: every surface is the mesh thread's, the frames
// are drawn with surfaces a few frames from their own, the simulation keeps
// its rate, and every frame is accounted for.
TEST(LivePipeline, RealTimeMeshThreadBuildsTheSurfacesOffTheStep) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  LiveOptions o = options_for(calib);
  o.realtime = true;
  o.mesh_thread = LiveOptions::MeshThread::kOn;
  const std::string other = source_dir() + "/calib/scenes/drop_on_box.yaml";
  o.more_scenes.emplace_back(sim::load_scene(other), other);
  o.hooks.mesh = [](FrameId id) {
    if (id >= 50 && id < 53) std::this_thread::sleep_for(std::chrono::milliseconds(60));
  };
  LivePipeline* p = nullptr;
  bool switched = false, reset = false;
  Collect sink(
      [&](const FrameRecord& r, const cv::Mat&, const cv::Mat&) {
        if (r.frame_id >= 20 && !switched) switched = true, p->request_next_scene();
        if (r.frame_id >= 40 && !reset) reset = true, p->request_reset();
      },
      true);
  LivePipeline pipeline(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 90), o, &sink);
  p = &pipeline;
  const LiveReport rep = run_to_end(pipeline, 60);
  EXPECT_TRUE(rep.mesh_thread);
  EXPECT_GT(rep.mesh.out, 40u) << "surfaces built on the mesh thread";
  EXPECT_EQ(rep.meshes, rep.mesh.out) << "every surface published came from the mesh thread";
  EXPECT_EQ(rep.mesh.in, rep.mesh.out) << "every hand-off was built, the last one too";
  EXPECT_EQ(rep.unaccounted(), 0u);
  ASSERT_GT(sink.records.size(), 60u);
  // In real time the pose stage hands a frame to the renderer and its tool
  // sample to the simulation at once, so a surface may be a frame ahead of
  // the image as well as behind it.
  std::size_t with_surface = 0, recent = 0;
  for (const FrameRecord& r : sink.records) {
    if (r.surface_frame == kNoFrame) continue;
    ++with_surface;
    recent += std::abs(r.surface_frame - r.frame_id) <= 3;
    EXPECT_GT(r.triangles, 0u) << "frame " << r.frame_id;
  }
  EXPECT_GT(with_surface, sink.records.size() - 10);
  EXPECT_GT(recent, with_surface * 8 / 10) << "surfaces within 3 frames of the image drawn over";
  EXPECT_GT(rep.sim_steps, 300u) << "the simulation kept its rate (90 frames at 30 fps = 360 steps at 120 Hz)";
  EXPECT_FALSE(rep.nan);
}

// The mesh thread is for real time only, and auto leaves it off on the CPU.
TEST(LivePipeline, MeshThreadOnlyInRealTimeAndOnCudaByDefault) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(640, 480);
  for (const auto& [realtime, choice, expected] :
       {std::tuple{false, LiveOptions::MeshThread::kOn, false}, std::tuple{true, LiveOptions::MeshThread::kAuto, false},
        std::tuple{true, LiveOptions::MeshThread::kOff, false}}) {
    LiveOptions o = options_for(calib);
    o.realtime = realtime;
    o.mesh_thread = choice;
    o.sim_backend = "cpu";
    Collect sink({}, false);
    LivePipeline pipeline(synthetic(calib, capture::SyntheticScript::preset("default", "test"), 8), o, &sink);
    const LiveReport rep = run_to_end(pipeline, 60);
    EXPECT_EQ(rep.mesh_thread, expected) << "realtime " << realtime;
    EXPECT_EQ(rep.mesh.out, 0u);
    EXPECT_GT(rep.meshes, 0u) << "the sim step built the surfaces";
  }
}

}  // namespace
}  // namespace arfluid::live
