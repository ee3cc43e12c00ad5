// A short `arfluid stress` run (the test suite runs it under ThreadSanitizer too).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "live/stress.hpp"

namespace arfluid::live {
namespace {

TEST(Stress, ShortRunHoldsEveryInvariant) {
  StressOptions o;
  const char* d = std::getenv("ARFLUID_SOURCE_DIR");
  o.scene = std::string(d != nullptr ? d : ARFLUID_TEST_SOURCE_DIR) + "/calib/scenes/tank_ball.yaml";
  o.duration_s = 8;
  o.width = 320;
  o.height = 240;
  o.seed = 5;
  const StressResult r = run_stress(o, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  for (const std::string& f : r.failures) ADD_FAILURE() << f;
  EXPECT_GE(r.cycles, 2);
  EXPECT_GT(r.rendered, 0u);
  EXPECT_EQ(r.unaccounted, 0u);
  EXPECT_EQ(r.order_violations, 0u);
  EXPECT_GT(r.stalls, 0u);
}

}  // namespace
}  // namespace arfluid::live
