// FixedRateLoop: steps on the grid t_k = t0 + k*period, late steps counted,
// catch-up and skip as declared; first with a scripted clock (exact counts),
// then for 2 s on the real clock inside a Stage with a stalled step.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "runtime/fixed_rate_loop.hpp"
#include "runtime/stage.hpp"

namespace arfluid {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(FixedRateLoop, StepsOnTheGridWhenOnTime) {
  FixedRateLoop loop({10 * kMs, Overrun::kCatchUp, 4});
  const std::int64_t t0 = 1'000 * kMs;
  loop.start(t0);
  std::int64_t now = t0 - 3 * kMs;  // started a little early
  for (int k = 0; k < 1000; ++k) {
    const auto tick = loop.next(now);
    ASSERT_EQ(tick.index, k);
    ASSERT_EQ(tick.t_ns, t0 + k * 10 * kMs);
    now = tick.t_ns + 2 * kMs;  // woke on time, worked 2 ms
  }
  EXPECT_EQ(loop.late(), 0u);
  EXPECT_EQ(loop.skipped(), 0u);
  EXPECT_EQ(loop.steps(), 1000u);
}

TEST(FixedRateLoop, StallCatchUpRunsMissedStepsBackToBack) {
  FixedRateLoop loop({10 * kMs, Overrun::kCatchUp, 8});
  loop.start(0);
  std::vector<std::int64_t> ran;
  std::int64_t now = 0;
  for (int i = 0; i < 20; ++i) {
    const auto tick = loop.next(now);
    ran.push_back(tick.index);
    now = std::max(now, tick.t_ns);           // sleep until due (or not, when behind)
    now += tick.index == 5 ? 35 * kMs : kMs;  // step 5 stalls for 3.5 periods
  }
  // Step 5 ends at 85 ms: 6, 7, 8 were due and run at once, each told its own t_k.
  for (int i = 0; i < 20; ++i) EXPECT_EQ(ran[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(loop.skipped(), 0u);
  EXPECT_EQ(loop.late(), 3u);  // 5 (the stall), 6 and 7 (ended after 70, 80 ms)
}

TEST(FixedRateLoop, StallSkipJumpsToTheNextGridPoint) {
  FixedRateLoop loop({10 * kMs, Overrun::kSkip, 0});
  loop.start(0);
  std::vector<std::int64_t> ran;
  std::int64_t now = 0;
  for (int i = 0; i < 10; ++i) {
    const auto tick = loop.next(now);
    ran.push_back(tick.index);
    EXPECT_GE(tick.t_ns, now) << "a skip step is never run behind its time";
    now = std::max(now, tick.t_ns);
    now += tick.index == 5 ? 35 * kMs : kMs;
  }
  EXPECT_EQ(ran, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 9, 10, 11, 12}));
  EXPECT_EQ(loop.skipped(), 3u);
  EXPECT_EQ(loop.late(), 1u);
}

TEST(FixedRateLoop, CatchUpIsBounded) {
  FixedRateLoop loop({10 * kMs, Overrun::kCatchUp, 4});
  loop.start(0);
  loop.next(0);                               // step 0
  auto tick = loop.next(0 + 205 * kMs);       // step 0 stalled 20.5 periods: 1..20 missed
  EXPECT_EQ(tick.index, 17);                  // the newest 4 of them (17..20) run
  EXPECT_EQ(loop.skipped(), 16u);
  EXPECT_EQ(loop.late(), 1u);
  for (std::int64_t k = 18; k <= 20; ++k) EXPECT_EQ(loop.next(205 * kMs).index, k);
  EXPECT_EQ(loop.next(205 * kMs).index, 21);  // back on the grid, due at 210 ms
}

TEST(FixedRateLoop, RejectsBadOptions) {
  EXPECT_THROW(FixedRateLoop({0, Overrun::kSkip, 0}), std::invalid_argument);
  EXPECT_THROW(FixedRateLoop({kMs, Overrun::kCatchUp, -1}), std::invalid_argument);
}

struct Record {
  std::int64_t index, t_ns, start_ns;
};

// 2 s at 100 Hz on the real clock; the first step run from index 50 on (50,
// unless a loaded machine made the loop skip it) stalls 35 ms.
std::vector<Record> run_real(FixedRateLoop& loop, std::int64_t& t0, std::int64_t& stalled) {
  std::vector<Record> rec;
  rec.reserve(400);
  t0 = now_ns() + 5 * kMs;
  loop.start(t0);
  const std::int64_t end = t0 + 2000 * kMs;
  std::atomic<bool> finished{false};
  Stage stage({"fixed-rate-test"}, [&](StageContext& ctx) {
    if (finished) return false;
    const auto tick = loop.next(now_ns());
    if (tick.t_ns >= end) {
      finished = true;
      return false;
    }
    if (!ctx.sleep_until(tick.t_ns)) return false;
    rec.push_back({tick.index, tick.t_ns, now_ns()});
    if (tick.index >= 50 && stalled < 0) {
      stalled = tick.index;
      ctx.sleep_until(now_ns() + 35 * kMs);
    }
    return true;
  });
  stage.start();
  while (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  stage.stop();
  return rec;
}

TEST(FixedRateLoop, RealClockTwoSecondsSkip) {
  FixedRateLoop loop({10 * kMs, Overrun::kSkip, 0});
  std::int64_t t0 = 0, stalled = -1;
  const auto rec = run_real(loop, t0, stalled);
  ASSERT_FALSE(rec.empty());
  ASSERT_GE(stalled, 50);
  std::int64_t prev = -1;
  bool ran_during_stall = false;
  for (const Record& r : rec) {
    EXPECT_EQ(r.t_ns, t0 + r.index * 10 * kMs) << "off the grid";
    EXPECT_GE(r.start_ns, r.t_ns) << "step " << r.index << " ran early";
    EXPECT_GT(r.index, prev);
    prev = r.index;
    ran_during_stall |= r.index > stalled && r.index <= stalled + 3;
  }
  EXPECT_FALSE(ran_during_stall) << "the steps passed during the stall must be skipped";
  EXPECT_GE(loop.late(), 1u);
  EXPECT_GE(loop.skipped(), 3u);
  // Every grid point up to the end is accounted for: run or skipped (no drift).
  EXPECT_EQ(rec.size() + loop.skipped(), 200u);
}

TEST(FixedRateLoop, RealClockTwoSecondsCatchUp) {
  FixedRateLoop loop({10 * kMs, Overrun::kCatchUp, 50});
  std::int64_t t0 = 0, stalled = -1;
  const auto rec = run_real(loop, t0, stalled);
  ASSERT_EQ(rec.size(), 200u) << "catch-up runs every step";
  ASSERT_EQ(stalled, 50);
  for (std::size_t i = 0; i < rec.size(); ++i) {
    EXPECT_EQ(rec[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(rec[i].t_ns, t0 + rec[i].index * 10 * kMs) << "off the grid";
    EXPECT_GE(rec[i].start_ns, rec[i].t_ns) << "step " << i << " ran early";
  }
  // 51..53 ran behind their time, back to back, right after the stall.
  EXPECT_GT(rec[51].start_ns, rec[53].t_ns);
  EXPECT_GE(loop.late(), 3u);
  EXPECT_EQ(loop.skipped(), 0u);
}

}  // namespace
}  // namespace arfluid
