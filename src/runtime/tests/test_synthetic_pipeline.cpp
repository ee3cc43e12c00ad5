// The runtime demo pipeline: frames flow through all four threads, the sim
// steps at its rate, and every frame is accounted for after a clean stop.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "runtime/bench/synthetic_pipeline.hpp"

namespace arfluid::demo {
namespace {

TEST(SyntheticPipeline, RunsAndAccountsForEveryFrame) {
  Tracer tracer;
  DemoOptions o;
  o.fps = 60;
  o.particles = 512;
  o.tracer = &tracer;
  SyntheticPipeline p(o);
  p.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  p.stop();
  ASSERT_FALSE(p.failed());
  const DemoReport r = p.report();
  EXPECT_GT(r.capture.out, 5u);
  EXPECT_GT(r.render.out, 0u);
  EXPECT_GT(r.sim.out, 10u);
  // Drained at stop: every frame handed on is rendered or counted as evicted.
  EXPECT_EQ(r.capture.out, r.pose.in + r.frames_evicted);
  EXPECT_EQ(r.pose.out, r.render.in + r.render_evicted);
  EXPECT_EQ(r.render.in, r.render.out);
  EXPECT_EQ(r.grab_to_render.total, r.render.out);
  EXPECT_GT(r.grab_to_render.quantile(0.5), 0);
  EXPECT_EQ(r.pose.dropped + r.render.dropped, 0u) << "nothing should be left to discard after a drain";
  // Restartable.
  p.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  p.stop();
  EXPECT_GT(p.report().render.out, r.render.out);
}

TEST(SyntheticPipeline, RejectsBadOptions) {
  DemoOptions o;
  o.fps = -3;
  EXPECT_THROW(SyntheticPipeline{o}, std::invalid_argument);
}

}  // namespace
}  // namespace arfluid::demo
