// The runtime demo's four stages and their wiring (see synthetic_pipeline.hpp).
#include "runtime/bench/synthetic_pipeline.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "runtime/bounded_fifo.hpp"
#include "runtime/buffer_pool.hpp"
#include "runtime/fifo_tokens.hpp"
#include "runtime/mailbox.hpp"
#include "runtime/pose.hpp"
#include "runtime/stamped.hpp"

namespace arfluid::demo {

namespace {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // grey, row-major
};
using ImageRef = BufferPool<Image>::Handle;

struct FrameWithPose {
  ImageRef image;
  Pose T_world_tool = Pose::Identity();
  bool tool_found = false;
};

struct Particles {
  std::vector<Eigen::Vector3f> points;  // world frame, metres
};

// A pinhole camera 0.6 m above the board centre looking straight down, so the
// board's x runs along the image's u and its y against v (z is out of the board).
struct DemoCamera {
  double fx, fy, cx, cy;
  static constexpr double kHeight_m = 0.6;
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const {
    const double z = kHeight_m - p_world.z();
    return {cx + fx * p_world.x() / z, cy - fy * p_world.y() / z};
  }
  Eigen::Vector3d unproject_on_plane(double u, double v, double height_m) const {
    const double z = kHeight_m - height_m;
    return {(u - cx) / fx * z, -(v - cy) / fy * z, height_m};
  }
};

constexpr std::uint8_t kMarkerGrey = 255;
constexpr std::uint8_t kMarkerThreshold = 240;
constexpr double kMarkerOrbit_m = 0.06;
constexpr double kToolHeight_m = 0.03;
constexpr float kToolRadius_m = 0.025f;
constexpr float kBoxHalf_m = 0.1f;

}  // namespace

struct SyntheticPipeline::Impl {
  explicit Impl(const DemoOptions& o)
      : options(o),
        camera{o.width * 0.9, o.width * 0.9, o.width / 2.0, o.height / 2.0},
        pool(2 * o.frame_queue + 4,
             [&](Image& im) {
               im.width = o.width;
               im.height = o.height;
               im.pixels.assign(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height), 0);
             }),
        frames(o.frame_queue, OnFull::kDropOldest),
        to_render(o.frame_queue, OnFull::kDropOldest),
        poses(Stamped<Pose>{kNoFrame, 0, 0, Pose::Identity()}),
        meshes(Stamped<Particles>{kNoFrame, 0, 0, Particles{std::vector<Eigen::Vector3f>(
                                                         static_cast<std::size_t>(o.particles))}}),
        frame_tokens(frames),
        render_tokens(to_render),
        camera_loop({s_to_ns(1.0 / o.fps), Overrun::kSkip, 0}),
        sim_loop({s_to_ns(1.0 / o.sim_rate_hz), Overrun::kCatchUp, 4}),
        particles(static_cast<std::size_t>(o.particles)),
        velocities(static_cast<std::size_t>(o.particles), Eigen::Vector3f::Zero()),
        canvas(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height)),
        capture({"capture", StopPolicy::kDrain}, [this](StageContext& c) { return capture_body(c); }),
        pose({"pose", StopPolicy::kDrain}, [this](StageContext& c) { return pose_body(c); },
             [this] { return frames.clear(); }),
        sim({"sim", StopPolicy::kDrain}, [this](StageContext& c) { return sim_body(c); }),
        render({"render", StopPolicy::kDrain}, [this](StageContext& c) { return render_body(c); },
               [this] { return to_render.clear(); }) {
    if (!(o.fps > 0) || !(o.sim_rate_hz > 0) || o.width < 64 || o.height < 64 || o.particles < 1) {
      throw std::invalid_argument("SyntheticPipeline: fps and sim rate must be positive, images at least 64x64");
    }
    frames.connect(&pose.doorbell());
    to_render.connect(&render.doorbell());
    // Particles start as a block of liquid in the box's lower half.
    const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(o.particles))));
    for (int i = 0; i < o.particles; ++i) {
      const float s = 2.0f * kBoxHalf_m / static_cast<float>(side + 1);
      particles[static_cast<std::size_t>(i)] = {-kBoxHalf_m + s * static_cast<float>(i % side + 1),
                                                -kBoxHalf_m + s * static_cast<float>((i / side) % side + 1),
                                                0.5f * s * static_cast<float>(i / (side * side) + 1)};
    }
    if (o.tracer != nullptr) {
      for (Stage* s : {&capture, &pose, &sim, &render}) s->set_trace(o.tracer->add_thread(s->name()));
    }
    pipeline.add(capture);
    pipeline.add(pose);
    pipeline.add(sim);
    pipeline.add(render);
  }

  // ---- capture: the synthetic camera, paced by its own fixed-rate loop ----
  bool capture_body(StageContext& ctx) {
    if (ctx.stopping()) return false;
    const FixedRateLoop::Tick tick = camera_loop.next(now_ns());
    camera_skipped.store(camera_loop.skipped(), std::memory_order_relaxed);
    if (!ctx.sleep_until(tick.t_ns)) return false;
    const std::int64_t grab_ns = now_ns();
    TraceScope scope(ctx.trace(), "capture", next_frame_id);
    ImageRef image = pool.try_acquire();
    if (!image) {  // every buffer in flight: the camera drops this frame
      ctx.count_dropped();
      return true;
    }
    draw_frame(*image, ns_to_s(grab_ns - start_ns));
    const FrameId id = next_frame_id++;
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kGrab, id, grab_ns);
    if (frames.try_push(frame_tokens.producer(), Stamped<ImageRef>{id, grab_ns, grab_ns, std::move(image)})) {
      ctx.count_out();
    } else {
      ctx.count_dropped();
    }
    return true;
  }

  void draw_frame(Image& im, double t_s) const {
    const double a = t_s;  // one radian per second around the board centre
    const Eigen::Vector2d c = camera.project({kMarkerOrbit_m * std::cos(a), kMarkerOrbit_m * std::sin(a), kToolHeight_m});
    const double r_px = 0.02 * camera.fx / (DemoCamera::kHeight_m - kToolHeight_m);
    const int shade = static_cast<int>(t_s * 60.0);
    for (int v = 0; v < im.height; ++v) {
      std::uint8_t* row = &im.pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(im.width)];
      const double dv2 = (v - c.y()) * (v - c.y());
      for (int u = 0; u < im.width; ++u) {
        const double du = u - c.x();
        row[u] = du * du + dv2 < r_px * r_px ? kMarkerGrey
                                             : static_cast<std::uint8_t>(40 + ((u + v + shade) & 0x7f));
      }
    }
  }

  // ---- pose: find the marker, publish its pose, pass the frame on ----
  bool pose_body(StageContext& ctx) {
    Stamped<ImageRef> f;
    if (!frames.try_pop(frame_tokens.consumer(), f)) return false;
    ctx.count_in();
    TraceScope scope(ctx.trace(), "pose", f.frame_id);
    const Image& im = *f.value;
    double su = 0, sv = 0;
    std::int64_t n = 0;
    for (int v = 0; v < im.height; ++v) {
      const std::uint8_t* row = &im.pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(im.width)];
      for (int u = 0; u < im.width; ++u) {
        if (row[u] >= kMarkerThreshold) {
          su += u;
          sv += v;
          ++n;
        }
      }
    }
    FrameWithPose out;
    out.tool_found = n > 0;
    if (out.tool_found) {
      const Eigen::Vector3d p = camera.unproject_on_plane(su / static_cast<double>(n), sv / static_cast<double>(n),
                                                          kToolHeight_m);
      out.T_world_tool = make_pose(p, Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(p.y(), p.x()),
                                                                           Eigen::Vector3d::UnitZ())));
      poses.publish(Stamped<Pose>{f.frame_id, f.t_ns, f.origin_ns, out.T_world_tool});
    }
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kDetectDone, f.frame_id, now_ns());
    out.image = std::move(f.value);
    if (to_render.try_push(render_tokens.producer(), Stamped<FrameWithPose>{f.frame_id, f.t_ns, f.origin_ns, std::move(out)})) {
      ctx.count_out();
    } else {
      ctx.count_dropped();
    }
    return true;
  }

  // ---- sim: particles at a fixed rate, each step at its own t_k ----
  bool sim_body(StageContext& ctx) {
    const FixedRateLoop::Tick tick = sim_loop.next(now_ns());
    sim_late.store(sim_loop.late(), std::memory_order_relaxed);
    sim_skipped.store(sim_loop.skipped(), std::memory_order_relaxed);
    if (!ctx.sleep_until(tick.t_ns)) return false;
    poses.update();
    const Stamped<Pose>& pose_in = poses.front();
    const bool have_tool = poses.front_seq() != 0;
    if (have_tool) ctx.count_in();
    TraceScope scope(ctx.trace(), "sim_step", pose_in.frame_id);
    step_particles(have_tool ? pose_in.value.translation().cast<float>() : Eigen::Vector3f(0, 0, 10),
                   static_cast<float>(ns_to_s(sim_loop.period_ns())));
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kSimStep, pose_in.frame_id, now_ns());
    Stamped<Particles>& out = meshes.back();
    std::copy(particles.begin(), particles.end(), out.value.points.begin());
    out.frame_id = pose_in.frame_id;
    out.t_ns = tick.t_ns;
    out.origin_ns = pose_in.origin_ns;
    meshes.publish();
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kMeshDone, pose_in.frame_id, now_ns());
    ctx.count_out();
    return true;
  }

  // Symplectic Euler under gravity; the box and the tool's sphere push back.
  void step_particles(const Eigen::Vector3f& tool, float dt) {
    const Eigen::Vector3f g(0, 0, -9.81f);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      Eigen::Vector3f& x = particles[i];
      Eigen::Vector3f& v = velocities[i];
      v = 0.995f * (v + dt * g);
      x += dt * v;
      const Eigen::Vector3f d = x - tool;
      const float dist = d.norm();
      if (dist < kToolRadius_m && dist > 1e-6f) {
        const Eigen::Vector3f n = d / dist;
        x = tool + kToolRadius_m * n;
        v -= std::min(0.0f, v.dot(n)) * n;
      }
      for (int k = 0; k < 3; ++k) {
        const float lo = k == 2 ? 0.0f : -kBoxHalf_m;
        const float hi = k == 2 ? 2 * kBoxHalf_m : kBoxHalf_m;
        if (x[k] < lo) {
          x[k] = lo;
          v[k] = std::max(0.0f, v[k]);
        } else if (x[k] > hi) {
          x[k] = hi;
          v[k] = std::min(0.0f, v[k]);
        }
      }
    }
  }

  // ---- render: the frame as background, the newest particles over it ----
  bool render_body(StageContext& ctx) {
    Stamped<FrameWithPose> f;
    if (!to_render.try_pop(render_tokens.consumer(), f)) return false;
    ctx.count_in();
    TraceScope scope(ctx.trace(), "render", f.frame_id);
    meshes.update();
    const Image& im = *f.value.image;
    std::copy(im.pixels.begin(), im.pixels.end(), canvas.begin());
    for (const Eigen::Vector3f& p : meshes.front().value.points) {
      const Eigen::Vector2d uv = camera.project(p.cast<double>());
      const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
      if (u >= 0 && v >= 0 && u < im.width && v < im.height) {
        canvas[static_cast<std::size_t>(v) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(u)] = 0;
      }
    }
    f.value.image.reset();  // the camera may reuse the buffer now
    const std::int64_t done_ns = now_ns();
    if (ctx.trace() != nullptr) {
      ctx.trace()->point(TimingPoint::kRenderSubmit, f.frame_id, done_ns);
      ctx.trace()->point(TimingPoint::kPresent, f.frame_id, done_ns);
    }
    grab_to_render.record(done_ns - f.origin_ns);
    ctx.count_out();
    return true;
  }

  DemoOptions options;
  DemoCamera camera;
  BufferPool<Image> pool;
  BoundedFifo<Stamped<ImageRef>> frames;
  BoundedFifo<Stamped<FrameWithPose>> to_render;
  Mailbox<Stamped<Pose>> poses;
  Mailbox<Stamped<Particles>> meshes;
  FifoTokens<Stamped<ImageRef>> frame_tokens;
  FifoTokens<Stamped<FrameWithPose>> render_tokens;

  // Each belongs to one stage thread.
  FixedRateLoop camera_loop;
  FixedRateLoop sim_loop;
  FrameId next_frame_id = 0;
  std::vector<Eigen::Vector3f> particles;
  std::vector<Eigen::Vector3f> velocities;
  std::vector<std::uint8_t> canvas;

  // Read by report() from any thread.
  LatencyHistogram grab_to_render;
  std::atomic<std::uint64_t> camera_skipped{0};
  std::atomic<std::uint64_t> sim_late{0};
  std::atomic<std::uint64_t> sim_skipped{0};
  std::int64_t start_ns = 0;

  Stage capture, pose, sim, render;
  Pipeline pipeline;
};

SyntheticPipeline::SyntheticPipeline(const DemoOptions& options) : impl_(std::make_unique<Impl>(options)) {}

SyntheticPipeline::~SyntheticPipeline() { stop(); }

void SyntheticPipeline::start() {
  Impl& m = *impl_;
  // t0 a little ahead, so the threads are up before the first step is due
  // (else the camera would count its first frame as missed).
  m.start_ns = now_ns() + 5'000'000;
  // Both loops share t0 so camera frames and sim steps line up in a trace.
  m.camera_loop.start(m.start_ns);
  m.sim_loop.start(m.start_ns);
  m.pipeline.start();
}

void SyntheticPipeline::stop() { impl_->pipeline.stop(); }
bool SyntheticPipeline::failed() const noexcept { return impl_->pipeline.failed(); }
void SyntheticPipeline::rethrow_if_failed() const { impl_->pipeline.rethrow_if_failed(); }

DemoReport SyntheticPipeline::report() const {
  const Impl& m = *impl_;
  DemoReport r;
  r.t_ns = now_ns();
  r.capture = m.capture.counters();
  r.pose = m.pose.counters();
  r.sim = m.sim.counters();
  r.render = m.render.counters();
  r.camera_dropped = r.capture.dropped + m.camera_skipped.load(std::memory_order_relaxed);
  r.frames_evicted = m.frames.evicted_oldest();
  r.render_evicted = m.to_render.evicted_oldest();
  r.poses_overwritten = m.poses.overwritten();
  r.meshes_overwritten = m.meshes.overwritten();
  r.sim_late = m.sim_late.load(std::memory_order_relaxed);
  r.sim_skipped = m.sim_skipped.load(std::memory_order_relaxed);
  r.grab_to_render = m.grab_to_render.snapshot();
  return r;
}

}  // namespace arfluid::demo
