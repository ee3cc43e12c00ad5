// The live pipeline's wiring and its four stage bodies (see live_pipeline.hpp).
#include "live/live_pipeline.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "live/messages.hpp"
#include "mesh/surface_backend.hpp"
#include "render/scene.hpp"
#include "runtime/bounded_fifo.hpp"
#include "runtime/buffer_pool.hpp"
#include "runtime/errors.hpp"
#include "runtime/fifo_tokens.hpp"
#include "runtime/fixed_rate_loop.hpp"
#include "runtime/mailbox.hpp"
#include "runtime/pipeline.hpp"
#include "sim/backend_choice.hpp"
#include "sim/simulation.hpp"
#include "tracking/tracker.hpp"

namespace arfluid::live {

namespace {

constexpr std::size_t kSampleQueue = 64;
constexpr std::int64_t kDrainPollNs = 200'000;  // while draining, a stage waiting on its peer polls this often

// The instant of scene step k on media time (no accumulated rounding).
std::int64_t step_time_ns(std::int64_t k, double rate) { return std::llround(static_cast<double>(k) * 1e9 / rate); }

// Where tool solids wait while the tool is not in the scene: far below the tank.
Eigen::Isometry3f parked_pose(const sim::SceneDesc& scene, std::size_t i) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.translation() = scene.container.min - Eigen::Vector3f(0.0f, 0.0f, 1.0f + 0.5f * static_cast<float>(i));
  return T;
}

// The scene as the live simulation starts it: tool solids out of the tank
// (their `path` is for headless runs only), so the blocks fill completely.
sim::SceneDesc live_scene(sim::SceneDesc scene) {
  for (std::size_t i = 0; i < scene.solids.size(); ++i) {
    sim::SolidDesc& d = scene.solids[i];
    if (d.attach != sim::Attach::tool) continue;
    const Eigen::Isometry3f T = parked_pose(scene, i);
    d.path.clear();
    d.position = T.translation();
    d.rotation = Eigen::Quaternionf::Identity();
  }
  return scene;
}

}  // namespace

struct LivePipeline::Impl {
  Impl(std::unique_ptr<capture::FrameSource> src, LiveOptions o, FrameSink* s)
      : source(std::move(src)),
        options(std::move(o)),
        sink(s),
        realtime(options.realtime || source->live()),
        pool(2 * options.frame_queue + 4,
             [this](cv::Mat& m) { m.create(options.calib.image_height, options.calib.image_width, CV_8UC3); }),
        frames(options.frame_queue, realtime ? OnFull::kDropOldest : OnFull::kDropNewest),
        to_render(options.frame_queue, realtime ? OnFull::kDropOldest : OnFull::kDropNewest),
        to_sim(kSampleQueue, realtime ? OnFull::kDropOldest : OnFull::kDropNewest),
        frames_ends(frames),
        render_ends(to_render),
        sim_ends(to_sim),
        tracker(options.calib, options.markers),
        sim_loop({step_time_ns(1, options.scene.rate), Overrun::kCatchUp, 4}),
        capture({"capture", StopPolicy::kDrain}, [this](StageContext& c) { return capture_body(c); }),
        pose({"pose", StopPolicy::kDrain}, [this](StageContext& c) { return pose_body(c); },
             [this] { return frames.clear(); }),
        sim({"sim", StopPolicy::kDrain}, [this](StageContext& c) { return sim_body(c); },
            [this] { return to_sim.clear(); }),
        render({"render", StopPolicy::kDrain}, [this](StageContext& c) { return render_body(c); },
               [this] { return discard_render(); }),
        mesh_stage({"mesh", StopPolicy::kDrain}, [this](StageContext& c) { return mesh_body(c); }) {
    capture::check_image_size(options.calib, source->frame_size().width, source->frame_size().height,
                              "the calibration (for " + source->name() + ")");
    options.renderer.read_back = sink != nullptr && sink->wants_image();
    renderer = std::make_unique<render::Renderer>(options.calib, options.renderer, options.window);
    scenes.emplace_back(options.scene, options.scene_name);
    for (const auto& more : options.more_scenes) scenes.push_back(more);
    // Every scene checked before start, its backend too (--backend cuda that cannot run is refused here).
    std::string first_backend;
    for (const auto& [desc, name] : scenes) {
      const std::string backend = sim::pick_backend(options.sim_backend, desc).name;
      if (first_backend.empty()) first_backend = backend;
      sim::Simulation(live_scene(desc), name);
    }
    using MeshThread = LiveOptions::MeshThread;
    mesh_threaded = realtime && (options.mesh_thread == MeshThread::kOn ||
                                 (options.mesh_thread == MeshThread::kAuto && first_backend == "cuda"));
    load_scene(0, 0);
    frames.connect(&pose.doorbell());
    to_render.connect(&render.doorbell());
    to_sim.connect(&sim.doorbell());
    surfaces.connect(&render.doorbell());
    if (options.tracer != nullptr) {
      for (Stage* st : {&capture, &pose, &sim, &render}) st->set_trace(options.tracer->add_thread(st->name()));
      if (mesh_threaded) mesh_stage.set_trace(options.tracer->add_thread(mesh_stage.name()));
    }
    pipeline.add(capture);
    pipeline.add(pose);
    pipeline.add(sim);
    if (mesh_threaded) pipeline.add(mesh_stage);  // stopped after the sim, so its last hand-off is built
    pipeline.add(render);
  }

  // ---- capture: any source, into the pool, stamped on both clocks ----
  bool capture_body(StageContext& ctx) {
    if (ctx.stopping() || source_ended.load(std::memory_order_relaxed)) return false;
    // Lock-step: wait (on the doorbell the pose stage rings) until there is room.
    if (!realtime && frames.size() >= frames.capacity()) return false;
    const bool limit = options.max_frames >= 0 && frames_grabbed >= options.max_frames;
    std::optional<capture::StampedFrame> grabbed;
    if (!limit) {
      try {
        grabbed = source->grab();
        if (!grabbed && options.reopen) return reconnect(ctx, source->end_reason());
      } catch (const InputError& e) {
        if (!options.reopen) throw;
        return reconnect(ctx, e.what());
      }
    }
    if (!grabbed) {
      end_reason = limit ? "frame limit reached" : source->end_reason();
      source_ended.store(true, std::memory_order_release);
      return false;
    }
    ++frames_grabbed;
    // A reopened source counts from 0 again: ids and media time go on.
    grabbed->frame_id += id_offset;
    grabbed->value.media_ns += media_offset_ns;
    last_id = grabbed->frame_id;
    last_media_ns = grabbed->value.media_ns;
    capture::Frame& f = grabbed->value;
    capture::check_image_size(options.calib, f.bgr.cols, f.bgr.rows,
                              source->name() + " frame " + std::to_string(grabbed->frame_id));
    if (options.hooks.capture) options.hooks.capture(grabbed->frame_id);
    // A recorded source in real time shows each frame at its media time.
    if (realtime && !source->live() && !ctx.sleep_until(media_origin_ns + f.media_ns)) {
      camera_dropped.fetch_add(1, std::memory_order_relaxed);  // stopped before the frame was due: never taken in
      return false;
    }
    CameraFrame out;
    out.frame_id = grabbed->frame_id;
    out.grab_ns = realtime && !source->live() ? now_ns() : grabbed->t_ns;
    out.media_ns = source->live() ? out.grab_ns - media_origin_ns : f.media_ns;
    out.truth = f.truth;
    TraceScope scope(ctx.trace(), "capture", out.frame_id);
    out.image = pool.try_acquire();
    if (!out.image) {  // every buffer in flight: dropped as a camera drops a frame
      camera_dropped.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    f.bgr.copyTo(*out.image);
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kGrab, out.frame_id, out.grab_ns);
    ctx.count_out();
    out.pushed_ns = now_ns();
    t_capture.record(out.pushed_ns - out.grab_ns);
    if (!frames.try_push(frames_ends.producer(), std::move(out))) ctx.count_dropped();
    return true;
  }

  // The source failed or ended and is to be opened again: wait, retry until it
  // opens (or the pipeline stops). Returns the body's "did work".
  bool reconnect(StageContext& ctx, const std::string& why) {
    {
      const std::lock_guard<std::mutex> lock(loss_mutex);  // only with report(), never on the hot path
      last_loss = why;
    }
    std::fprintf(stderr, "arfluid: %s lost (%s); reopening\n", source->name().c_str(), why.c_str());
    while (ctx.sleep_until(now_ns() + options.reconnect_wait_ns)) {
      try {
        auto fresh = options.reopen();
        if (fresh->frame_size() != source->frame_size()) {
          throw InputError(fresh->name(), "reopened at another size than the calibration's");
        }
        source = std::move(fresh);
        id_offset = last_id + 1;
        media_offset_ns = last_media_ns + s_to_ns(1.0 / std::max(1.0, source->fps()));
        reconnects.fetch_add(1, std::memory_order_relaxed);
        std::fprintf(stderr, "arfluid: %s open again\n", source->name().c_str());
        return true;
      } catch (const InputError& e) {
        std::fprintf(stderr, "arfluid: reopening failed (%s); retrying\n", e.what());
      }
    }
    return false;
  }

  // ---- pose: markers, flips, filters ----
  bool pose_body(StageContext& ctx) {
    if (!realtime && (to_render.size() >= to_render.capacity() || to_sim.size() >= to_sim.capacity())) return false;
    CameraFrame f;
    if (!frames.try_pop(frames_ends.consumer(), f)) return false;
    if (!realtime) capture.doorbell().ring();
    ctx.count_in();
    const std::int64_t pose_start_ns = now_ns();
    t_wait_pose.record(pose_start_ns - f.pushed_ns);
    if (options.hooks.pose) options.hooks.pose(f.frame_id);
    TraceScope scope(ctx.trace(), "pose", f.frame_id);
    const tracking::TrackedFrame t = tracker.process(f.frame_id, f.media_ns, *f.image);

    TrackedCameraFrame out;
    out.world_found = t.world_found;
    // The frame is drawn with the camera filter's pose at the frame's time,
    // updated with this frame's board: the board's tilt measured from one frame
    // wanders by 1-2 degrees when the tool hides part of it (4-12 px at the
    // tank's top corners at 640x480), the filter's by a quarter of that. When
    // the board is lost, the last good pose is kept.
    if (t.world_found && t.camera.has_pose()) {
      last_camera = t.camera.pose;
      have_camera = true;
    }
    out.camera_held = !t.world_found;
    out.T_world_camera = last_camera;
    out.tool_found = t.tool_found;
    out.tool_state = t.tool.state;
    out.T_world_tool = t.tool.pose;
    out.pose_start_ns = pose_start_ns;
    out.detect_done_ns = now_ns();
    t_pose.record(out.detect_done_ns - pose_start_ns);
    world_found.fetch_add(t.world_found ? 1 : 0, std::memory_order_relaxed);
    tool_found.fetch_add(t.tool_found ? 1 : 0, std::memory_order_relaxed);
    camera_held.store(out.camera_held && have_camera, std::memory_order_relaxed);

    ToolSample sample;
    sample.frame_id = f.frame_id;
    sample.grab_ns = f.grab_ns;
    sample.media_ns = f.media_ns;
    sample.measured = t.tool_found && t.tool.state == tracking::TrackState::Tracking &&
                      t.tool_update != tracking::UpdateResult::Rejected;
    sample.T_world_tool = t.tool.pose;
    sample.velocity = t.tool.velocity;
    sample.angular_velocity = t.tool.angular_velocity;
    if (!to_sim.try_push(sim_ends.producer(), std::move(sample))) ctx.count_dropped();
    if (ctx.trace() != nullptr) {
      ctx.trace()->point(TimingPoint::kDetectDone, f.frame_id, t.detect_done_ns);
      ctx.trace()->point(TimingPoint::kFilterDone, f.frame_id, t.filter_done_ns);
    }
    out.frame = std::move(f);
    if (to_render.try_push(render_ends.producer(), std::move(out))) ctx.count_out();
    else ctx.count_dropped();
    return true;
  }

  // ---- sim + mesh ----
  bool sim_body(StageContext& ctx) {
    if (!sim_started) {
#ifdef _OPENMP
      omp_set_num_threads(std::max(1, options.sim_threads));
#endif
      sim_tid.store(static_cast<pid_t>(::gettid()), std::memory_order_release);
      sim_started = true;
    }
    if (reset_requested.exchange(false, std::memory_order_acq_rel)) load_scene(scene_index, scene_now_ns());
    if (next_scene_requested.exchange(false, std::memory_order_acq_rel))
      load_scene((scene_index + 1) % scenes.size(), scene_now_ns());
    const bool worked = realtime ? sim_realtime(ctx) : sim_lockstep(ctx);
    if (!worked && ctx.stopping()) sim_done.store(true, std::memory_order_release);  // its drain ends here
    return worked;
  }

  // Lock-step: one tool sample per frame; step exactly to its media time, mesh, publish.
  bool sim_lockstep(StageContext& ctx) {
    // The renderer must have taken the last surface first, so frame n is drawn with frame n's state.
    if (published_frame != kNoFrame && render_taken.load(std::memory_order_acquire) < published_frame) {
      if (!ctx.stopping()) return false;
      ctx.sleep_until(now_ns() + kDrainPollNs);  // the renderer still runs while the sim drains
      return true;
    }
    ToolSample s;
    if (!to_sim.try_pop(sim_ends.consumer(), s)) return false;
    pose.doorbell().ring();
    ctx.count_in();
    take_sample(s);
    while (!nan && next_step_ns() <= s.media_ns) step_to(ctx, next_step_ns(), s.frame_id);
    publish_surface(ctx, s.frame_id, s.grab_ns, s.media_ns);
    return true;
  }

  // Real time: steps on the steady clock; a surface whenever a new camera frame came.
  bool sim_realtime(StageContext& ctx) {
    const FixedRateLoop::Tick tick = sim_loop.next(now_ns());
    sim_late.store(sim_loop.late(), std::memory_order_relaxed);
    sim_skipped.store(sim_loop.skipped(), std::memory_order_relaxed);
    if (!ctx.sleep_until(tick.t_ns)) return false;
    ToolSample batch[16];
    for (std::size_t n; (n = to_sim.try_pop_bulk(sim_ends.consumer(), batch, 16)) > 0;) {
      ctx.count_in(n);
      for (std::size_t i = 0; i < n; ++i) take_sample(batch[i]);
    }
    const std::int64_t t_media = tick.t_ns - media_origin_ns;
    if (!nan) step_to(ctx, t_media, newest_frame);
    if (newest_frame != published_frame) publish_surface(ctx, newest_frame, newest_grab_ns, t_media);
    return true;
  }

  void take_sample(const ToolSample& s) {
    if (s.frame_id > newest_frame) {
      newest_frame = s.frame_id;
      newest_grab_ns = s.grab_ns;
    }
    if (s.measured) motion.push({s.media_ns, s.T_world_tool, s.velocity, s.angular_velocity});
  }

  // One scene step ending at media time t, with the tool where the history puts it then.
  void step_to(StageContext& ctx, std::int64_t t_media_ns, FrameId frame) {
    if (options.hooks.sim) options.hooks.sim(steps_done);
    TraceScope scope(ctx.trace(), "sim_step", frame);
    const ToolAt a = motion.at(t_media_ns);
    tool_phase.store(static_cast<int>(a.phase), std::memory_order_relaxed);
    for (const std::size_t i : tool_solids) place_tool_solid(i, a);
    const std::int64_t step_start_ns = now_ns();
    if (!paused.load(std::memory_order_relaxed)) {
      if (!simulation->step()) {
        nan = true;
        nan_seen.store(true, std::memory_order_relaxed);
      }
    }
    t_sim_step.record(now_ns() - step_start_ns);
    ++steps_done;
    ++scene_steps;
    sim_steps.store(static_cast<std::uint64_t>(steps_done), std::memory_order_relaxed);
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kSimStep, frame, now_ns());
  }

  void place_tool_solid(std::size_t i, const ToolAt& a) {
    const Pose T_world_solid = a.T_world_tool * tool_offsets[i];
    const Eigen::Isometry3f T = T_world_solid.cast<float>();
    switch (a.phase) {
      case ToolPhase::kNone: return;
      case ToolPhase::kFollowing: {
        // The solid's origin moves with the tool's rigid motion (the filter's velocities).
        const Eigen::Vector3d v = a.velocity + a.angular_velocity.cross(T_world_solid.translation() -
                                                                        a.T_world_tool.translation());
        simulation->set_solid_motion(i, T, v.cast<float>(), a.angular_velocity.cast<float>());
        break;
      }
      case ToolPhase::kReturning: simulation->place_solid(i, T); break;
      case ToolPhase::kHeld: simulation->set_solid_motion(i, T, Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()); break;
      case ToolPhase::kParked:
        if (!parked[i]) simulation->place_solid(i, parked_pose(scene, i));
        parked[i] = true;
        return;
    }
    parked[i] = false;
  }

  // The surface of the step just run, for `frame`: built here and published,
  // or (mesh thread) handed to the mesh thread when it is idle; when it is
  // busy nothing happens and the caller asks again after its next step.
  void publish_surface(StageContext& ctx, FrameId frame, std::int64_t grab_ns, std::int64_t media_ns) {
    if (mesh_threaded) {
      if (mesh_job.load(std::memory_order_acquire) != kMeshIdle) return;
      // Idle: the back slot and the mesher's kept particles are this thread's until the flag is set.
      TraceScope scope(ctx.trace(), "mesh_hand_off", frame);
      mesher->keep(*simulation);
      describe_surface(surfaces.back(), frame, grab_ns, media_ns);
      published_frame = frame;
      mesh_job.store(kMeshHanded, std::memory_order_release);
      mesh_stage.doorbell().ring();
      ctx.count_out();
      return;
    }
    TraceScope scope(ctx.trace(), "mesh", frame);
    const std::int64_t mesh_start_ns = now_ns();
    Surface& out = surfaces.back();
    mesher->build(*simulation, out.liquid);
    describe_surface(out, frame, grab_ns, media_ns);
    published_frame = frame;
    t_mesh.record(now_ns() - mesh_start_ns);
    surfaces.publish();
    ctx.count_out();
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kMeshDone, frame, now_ns());
  }

  // Everything of a Surface but the liquid's geometry, from the step just run.
  void describe_surface(Surface& out, FrameId frame, std::int64_t grab_ns, std::int64_t media_ns) {
    out.liquid.frame_id = frame;
    out.liquid.t_ns = media_ns;
    out.solids.clear();
    out.T_tool_solid.clear();
    for (std::size_t i = 0; i < simulation->solid_count(); ++i) {
      if (parked[i]) continue;
      out.solids.push_back(simulation->solid(i));
      out.T_tool_solid.push_back(scene.solids[i].attach == sim::Attach::tool ? std::optional<Pose>(tool_offsets[i])
                                                                              : std::nullopt);
    }
    out.tank = scene.container;
    out.step = steps_done;
    out.media_ns = media_ns;
    out.grab_ns = grab_ns;
    out.penetrations = simulation->penetrations();
    out.nan = nan;
    max_penetrations.store(std::max(max_penetrations.load(std::memory_order_relaxed), out.penetrations),
                           std::memory_order_relaxed);
  }

  // ---- mesh (real time, LiveOptions::mesh_thread) ----
  // Builds the handed-off particles' surface into the back slot the sim stage
  // described, publishes it, and gives the slot back.
  bool mesh_body(StageContext& ctx) {
    if (!mesh_started) {
#ifdef _OPENMP
      // A CPU mesher here gets one thread: off the critical path it needs no
      // team, and a team would take the solver's cores.
      omp_set_num_threads(1);
#endif
      mesh_started = true;
    }
    if (mesh_job.load(std::memory_order_acquire) != kMeshHanded) return false;
    ctx.count_in();
    Surface& out = surfaces.back();
    const FrameId frame = out.liquid.frame_id;
    if (options.hooks.mesh) options.hooks.mesh(frame);
    {
      TraceScope scope(ctx.trace(), "mesh", frame);
      const std::int64_t mesh_start_ns = now_ns();
      mesher->build_kept(out.liquid);
      t_mesh.record(now_ns() - mesh_start_ns);
    }
    surfaces.publish();
    ctx.count_out();
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kMeshDone, frame, now_ns());
    mesh_job.store(kMeshIdle, std::memory_order_release);
    return true;
  }

  // Before the sim stage replaces the mesher (a new scene or a reset): the
  // mesh in hand finished, or the mesh thread gone.
  void wait_for_mesh_thread() {
    while (mesh_job.load(std::memory_order_acquire) != kMeshIdle && mesh_stage.running() && !mesh_stage.failed()) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }

  // The step after the last one run, on media time.
  std::int64_t next_step_ns() const { return scene_start_ns + step_time_ns(scene_steps + 1, scene.rate); }

  // Starts scene `index` of `scenes` at media time `start_ns` (its step 0);
  // the tool's history goes on, the liquid starts afresh.
  void load_scene(std::size_t index, std::int64_t start_ns) {
    if (mesh_threaded) wait_for_mesh_thread();
    scene_index = index;
    scene = scenes[index].first;
    const sim::BackendPick backend = sim::pick_backend(options.sim_backend, scene);
    simulation = std::make_unique<sim::Simulation>(live_scene(scene), scenes[index].second, backend.factory);
    // The surface on the simulation's hardware: a CUDA simulation is meshed where its particles are.
    mesher = mesh::pick_surface_backend(backend.name).factory(mesh::SurfaceParams{scene.particle_spacing});
    tool_solids.clear();
    tool_offsets.assign(simulation->solid_count(), Pose::Identity());
    for (std::size_t i = 0; i < simulation->solid_count(); ++i) {
      const sim::SolidDesc& d = scene.solids[i];
      if (d.attach != sim::Attach::tool) continue;
      tool_solids.push_back(i);
      tool_offsets[i] = make_pose(d.position.cast<double>(), d.rotation.cast<double>());  // T_tool_solid
    }
    parked.assign(simulation->solid_count(), true);
    simulation_particles.store(simulation->particle_count(), std::memory_order_relaxed);
    scene_start_ns = start_ns;
    scene_steps = 0;
    nan = false;
    if (realtime && sim_started) {
      // The grid of the new rate, from the next period on.
      sim_loop = FixedRateLoop({step_time_ns(1, scene.rate), Overrun::kCatchUp, 4});
      sim_loop.start(now_ns() + step_time_ns(1, scene.rate));
    }
  }

  // Where the current scene stands now, on media time.
  std::int64_t scene_now_ns() const { return scene_start_ns + step_time_ns(scene_steps, scene.rate); }

  // ---- render ----
  bool render_body(StageContext& ctx) {
    if (!pending) {
      TrackedCameraFrame f;
      if (!to_render.try_pop(render_ends.consumer(), f)) return false;
      if (!realtime) pose.doorbell().ring();
      ctx.count_in();
      pending = std::move(f);
    }
    surfaces.update();
    const FrameId frame = pending->frame.frame_id;
    if (!realtime && (surfaces.front_seq() == 0 || surfaces.front().liquid.frame_id < frame)) {
      // Lock-step: frame n waits for the simulation to reach it.
      if (!ctx.stopping()) return false;
      if (!sim_done.load(std::memory_order_acquire)) {
        ctx.sleep_until(now_ns() + kDrainPollNs);
        return true;
      }
    }
    if (options.hooks.render) options.hooks.render(frame);
    const Surface& surface = surfaces.front();
    if (!realtime) {
      render_taken.store(surface.liquid.frame_id, std::memory_order_release);
      sim.doorbell().ring();
    }
    draw(ctx, *pending, surface);
    pending.reset();  // the image goes back to the pool
    ctx.count_out();
    return true;
  }

  void draw(StageContext& ctx, const TrackedCameraFrame& f, const Surface& surface) {
    TraceScope scope(ctx.trace(), "render", f.frame.frame_id);
    const std::int64_t render_start_ns = now_ns();
    t_wait_render.record(render_start_ns - f.detect_done_ns);
    if (f.frame.truth) record_truth_errors(f, surface);
    axes.clear();
    axes.push_back(Pose::Identity());
    if (f.tool_state == tracking::TrackState::Tracking || f.tool_state == tracking::TrackState::Coasting)
      axes.push_back(f.T_world_tool);

    render::FrameInputs in;
    in.background = &*f.frame.image;
    in.T_world_camera = f.T_world_camera;
    in.liquid = {surface.liquid.positions, surface.liquid.normals, surface.liquid.indices};
    in.solids = surface.solids;
    in.solid_style = wireframe.load(std::memory_order_relaxed) ? render::SolidStyle::kWireframe
                                                                : render::SolidStyle::kFilled;
    if (surfaces.front_seq() != 0) in.tank = render::Tank{surface.tank.min, surface.tank.max};
    if (show_axes.load(std::memory_order_relaxed)) in.axes = axes;
    if (overlay.load(std::memory_order_relaxed)) {
      status_text(f, surface);
      in.overlay = status;
    }
    renderer->render(in);
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kRenderSubmit, f.frame.frame_id, now_ns());
    const bool want_image = options.renderer.read_back;
    if (want_image) {
      renderer->read_frame(rendered);
      // Complete now: its GPU time by the device's timestamp queries, drawn
      // in the trace from its submission (where the GPU start is unknown).
      const render::FrameTiming timing = renderer->last_timing();
      if (timing.gpu_ns >= 0) {
        t_render_gpu.record(timing.gpu_ns);
        if (ctx.trace() != nullptr)
          ctx.trace()->slice("gpu", f.frame.frame_id, timing.submit_ns, timing.submit_ns + timing.gpu_ns);
      }
    }
    const std::int64_t done_ns = now_ns();
    if (ctx.trace() != nullptr) ctx.trace()->point(TimingPoint::kPresent, f.frame.frame_id, done_ns);
    grab_to_render.record(done_ns - f.frame.grab_ns);
    t_render.record(done_ns - render_start_ns);
    pose_age.record(std::abs(f.frame.media_ns - surface.media_ns));
    if (sink == nullptr) return;
    record.frame_id = f.frame.frame_id;
    record.media_ns = f.frame.media_ns;
    record.grab_ns = f.frame.grab_ns;
    record.detect_done_ns = f.detect_done_ns;
    record.render_done_ns = done_ns;
    record.world_found = f.world_found;
    record.camera_held = f.camera_held;
    record.tool_found = f.tool_found;
    record.T_world_camera = f.T_world_camera;
    record.truth = f.frame.truth;
    record.solids.assign(surface.solids.begin(), surface.solids.end());
    record.surface_frame = surface.liquid.frame_id;
    record.surface_media_ns = surface.media_ns;
    record.surface_step = surface.step;
    record.triangles = surface.liquid.triangle_count();
    record.penetrations = surface.penetrations;
    record.nan = surface.nan;
    sink->on_frame(record, *f.frame.image, want_image ? &rendered : nullptr);
  }

  // Against the synthetic camera's truth: the camera pose drawn, and each tool solid drawn.
  void record_truth_errors(const TrackedCameraFrame& f, const Surface& surface) {
    const capture::FrameTruth& truth = *f.frame.truth;
    t_camera_um.record(std::llround((f.T_world_camera.translation() - truth.T_world_camera.translation()).norm() * 1e6));
    t_camera_mdeg.record(std::llround(rotation_angle_between(f.T_world_camera, truth.T_world_camera) * 180e3 / M_PI));
    if (!truth.tool_visible) return;
    for (std::size_t k = 0; k < surface.solids.size(); ++k) {
      if (!surface.T_tool_solid[k]) continue;
      const Eigen::Vector3d true_centre = (truth.T_world_tool * *surface.T_tool_solid[k]).translation();
      t_tool_um.record(std::llround((surface.solids[k].t_world_solid.cast<double>() - true_centre).norm() * 1e6));
    }
  }

  void status_text(const TrackedCameraFrame& f, const Surface& surface) {
    char buf[256];
    const auto lat = grab_to_render.snapshot();
    char timing[96];
    if (realtime) {
      std::snprintf(timing, sizeof timing, "latency p50 %.1f ms  p99 %.1f ms", static_cast<double>(lat.quantile(0.5)) * 1e-6,
                    static_cast<double>(lat.quantile(0.99)) * 1e-6);
    } else {  // queueing, not latency: frames wait their turn by design
      std::snprintf(timing, sizeof timing, "offline  t %.2f s", ns_to_s(f.frame.media_ns));
    }
    std::snprintf(buf, sizeof buf, "arfluid  frame %lld  board %s  tool %s\nsim step %lld  %zu particles  %zu triangles\n%s%s",
                  static_cast<long long>(f.frame.frame_id), f.world_found ? "ok" : "LOST (last pose held)",
                  to_string(static_cast<ToolPhase>(tool_phase.load(std::memory_order_relaxed))),
                  static_cast<long long>(surface.step), simulation_particles.load(std::memory_order_relaxed),
                  surface.liquid.triangle_count(), timing,
                  paused.load(std::memory_order_relaxed) ? "\nPAUSED" : "");
    status = buf;
  }

  std::uint64_t discard_render() {
    const std::uint64_t n = to_render.clear() + (pending ? 1 : 0);
    pending.reset();
    return n;
  }

  std::unique_ptr<capture::FrameSource> source;
  LiveOptions options;
  FrameSink* sink;
  const bool realtime;
  std::int64_t media_origin_ns = 0;

  BufferPool<cv::Mat> pool;
  BoundedFifo<CameraFrame> frames;
  BoundedFifo<TrackedCameraFrame> to_render;
  BoundedFifo<ToolSample> to_sim;
  Mailbox<Surface> surfaces;
  FifoTokens<CameraFrame> frames_ends;
  FifoTokens<TrackedCameraFrame> render_ends;
  FifoTokens<ToolSample> sim_ends;

  // capture stage only
  std::int64_t frames_grabbed = 0;
  FrameId id_offset = 0, last_id = kNoFrame;
  std::int64_t media_offset_ns = 0, last_media_ns = 0;
  mutable std::mutex loss_mutex;
  std::string last_loss;  // guarded by loss_mutex
  std::atomic<std::uint64_t> reconnects{0};

  // pose stage only
  tracking::Tracker tracker;
  Pose last_camera = Pose::Identity();
  bool have_camera = false;

  // sim stage only
  std::vector<std::pair<sim::SceneDesc, std::string>> scenes;  // the scene, then LiveOptions::more_scenes
  std::size_t scene_index = 0;
  sim::SceneDesc scene;               // the one running
  std::int64_t scene_start_ns = 0;    // media time of its step 0
  std::int64_t scene_steps = 0;       // steps run in it
  std::unique_ptr<sim::Simulation> simulation;
  std::unique_ptr<mesh::SurfaceBackend> mesher;
  ToolMotion motion;
  FixedRateLoop sim_loop;
  std::vector<std::size_t> tool_solids;
  std::vector<Pose> tool_offsets;  // T_tool_solid of each solid (identity for world solids)
  std::vector<bool> parked;
  std::int64_t steps_done = 0;
  FrameId newest_frame = kNoFrame, published_frame = kNoFrame;
  std::int64_t newest_grab_ns = 0;
  bool nan = false;
  bool sim_started = false;

  // sim and mesh stages: the mesh thread's hand-off (see publish_surface and mesh_body)
  static constexpr int kMeshIdle = 0, kMeshHanded = 1;
  bool mesh_threaded = false;  // set before start
  bool mesh_started = false;   // mesh stage only
  std::atomic<int> mesh_job{kMeshIdle};


  // render stage only
  std::unique_ptr<render::Renderer> renderer;
  std::optional<TrackedCameraFrame> pending;
  std::vector<Pose> axes;
  std::string status;
  cv::Mat rendered;
  FrameRecord record;

  // shared, written by one stage each
  std::atomic<bool> source_ended{false};
  std::string end_reason;  // written before source_ended is set
  std::atomic<std::uint64_t> camera_dropped{0}, world_found{0}, tool_found{0};
  std::atomic<std::uint64_t> sim_steps{0}, sim_late{0}, sim_skipped{0}, max_penetrations{0};
  std::atomic<FrameId> render_taken{kNoFrame};
  std::atomic<bool> camera_held{false}, sim_done{false}, nan_seen{false};
  std::atomic<pid_t> sim_tid{0};
  std::atomic<int> tool_phase{0};
  LatencyHistogram grab_to_render, pose_age;
  LatencyHistogram t_capture, t_wait_pose, t_pose, t_wait_render, t_render, t_render_gpu, t_sim_step, t_mesh;
  LatencyHistogram t_camera_um, t_camera_mdeg, t_tool_um;
  // controls
  std::atomic<bool> paused{false}, reset_requested{false}, next_scene_requested{false}, wireframe{false},
      show_axes{false}, overlay{false};
  std::atomic<std::size_t> simulation_particles{0};

  Stage capture, pose, sim, render, mesh_stage;
  Pipeline pipeline;
};

LivePipeline::LivePipeline(std::unique_ptr<capture::FrameSource> source, LiveOptions options, FrameSink* sink)
    : impl_(std::make_unique<Impl>(std::move(source), std::move(options), sink)) {
  impl_->overlay = impl_->options.overlay;
}

LivePipeline::~LivePipeline() { stop(); }

void LivePipeline::start() {
  Impl& m = *impl_;
  // Media time 0 a little ahead, so the threads are up before the first step is due.
  m.media_origin_ns = now_ns() + 20'000'000;
  // Tick k of the sim loop is the end of scene step k + 1.
  m.sim_loop.start(m.media_origin_ns + step_time_ns(1, m.options.scene.rate));
  m.pipeline.start();
}

void LivePipeline::stop() { impl_->pipeline.stop(); }

pid_t LivePipeline::sim_thread_id() const {
  while (impl_->sim_tid.load(std::memory_order_acquire) == 0 && impl_->sim.running()) std::this_thread::yield();
  return impl_->sim_tid.load(std::memory_order_acquire);
}
bool LivePipeline::failed() const noexcept { return impl_->pipeline.failed(); }
void LivePipeline::rethrow_if_failed() const { impl_->pipeline.rethrow_if_failed(); }
bool LivePipeline::realtime() const noexcept { return impl_->realtime; }
const capture::FrameSource& LivePipeline::source() const { return *impl_->source; }

bool LivePipeline::finished() const {
  if (!impl_->source_ended.load(std::memory_order_acquire)) return false;
  return report().unaccounted() == 0;
}

LiveReport LivePipeline::report() const {
  const Impl& m = *impl_;
  LiveReport r;
  r.t_ns = now_ns();
  r.capture = m.capture.counters();
  r.pose = m.pose.counters();
  r.sim = m.sim.counters();
  r.render = m.render.counters();
  r.mesh_thread = m.mesh_threaded;
  r.mesh = m.mesh_stage.counters();
  r.particles = m.simulation_particles.load(std::memory_order_relaxed);
  r.depth_frames = m.frames.size();
  r.depth_render = m.to_render.size();
  r.depth_samples = m.to_sim.size();
  r.bound_frames = m.frames.capacity();
  r.bound_render = m.to_render.capacity();
  r.bound_samples = m.to_sim.capacity();
  r.captured = r.capture.out;
  r.camera_dropped = m.camera_dropped.load(std::memory_order_relaxed);
  r.tracked = r.pose.in;
  r.world_found = m.world_found.load(std::memory_order_relaxed);
  r.tool_found = m.tool_found.load(std::memory_order_relaxed);
  r.rendered = r.render.out;
  r.dropped_capture_pose = m.frames.dropped() + r.capture.dropped + r.pose.dropped;
  r.dropped_pose_render = m.to_render.dropped() + r.render.dropped;
  r.samples_dropped = m.to_sim.dropped() + r.sim.dropped;
  r.sim_steps = m.sim_steps.load(std::memory_order_relaxed);
  r.sim_late = m.sim_late.load(std::memory_order_relaxed);
  r.sim_skipped = m.sim_skipped.load(std::memory_order_relaxed);
  r.meshes = m.surfaces.published();
  r.meshes_unseen = m.surfaces.overwritten();
  r.max_penetrations = m.max_penetrations.load(std::memory_order_relaxed);
  r.nan = m.nan_seen.load(std::memory_order_relaxed);
  r.reconnects = m.reconnects.load(std::memory_order_relaxed);
  {
    const std::lock_guard<std::mutex> lock(m.loss_mutex);
    r.last_loss = m.last_loss;
  }
  r.source_ended = m.source_ended.load(std::memory_order_acquire);
  if (r.source_ended) r.end_reason = m.end_reason;
  r.camera_held = m.camera_held.load(std::memory_order_relaxed);
  r.tool_phase = static_cast<ToolPhase>(m.tool_phase.load(std::memory_order_relaxed));
  r.grab_to_render = m.grab_to_render.snapshot();
  r.pose_age = m.pose_age.snapshot();
  r.stages = {m.t_capture.snapshot(),   m.t_wait_pose.snapshot(), m.t_pose.snapshot(),
              m.t_wait_render.snapshot(), m.t_render.snapshot(),  m.t_render_gpu.snapshot(), m.t_sim_step.snapshot(),
              m.t_mesh.snapshot(),      m.t_camera_um.snapshot(), m.t_camera_mdeg.snapshot(),
              m.t_tool_um.snapshot()};
  return r;
}

void LivePipeline::set_paused(bool p) { impl_->paused = p; }
void LivePipeline::request_reset() { impl_->reset_requested = true; }
void LivePipeline::request_next_scene() { impl_->next_scene_requested = true; }
void LivePipeline::set_wireframe(bool on) { impl_->wireframe = on; }
void LivePipeline::set_axes(bool on) { impl_->show_axes = on; }
void LivePipeline::set_overlay(bool on) { impl_->overlay = on; }

}  // namespace arfluid::live
