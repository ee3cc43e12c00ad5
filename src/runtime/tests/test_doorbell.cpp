// Doorbell and Cadence: the cadence locks onto a steady rhythm and only onto
// one, rides out a dropped or late arrival, learns a new rhythm, a doorbell
// counts how its waits ended, and one that waits by the cadence never misses or
// delays a ring it would have caught without it, and still times out on time.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "runtime/cadence.hpp"
#include "runtime/doorbell.hpp"

namespace arfluid {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(Cadence, LocksOntoASteadyRhythmAfterEightIntervals) {
  Cadence c;
  std::int64_t t = 5 * kMs;
  for (int i = 0; i < Cadence::kLockIntervals; ++i, t += kMs) {
    c.observe(t);
    EXPECT_FALSE(c.locked()) << "after " << i << " intervals";
  }
  c.observe(t);
  ASSERT_TRUE(c.locked());
  EXPECT_EQ(c.expected_ns(), t + kMs);
  EXPECT_LT(c.window_open_ns(), c.expected_ns());
  EXPECT_GT(c.window_close_ns(), c.expected_ns());
  EXPECT_LE(c.window_close_ns() - c.window_open_ns(), kMs / 2);
}

TEST(Cadence, NeverLocksOntoRandomGapsOrTooFastARhythm) {
  Cadence random_gaps;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> gap(kMs / 2, 2 * kMs);
  std::int64_t t = 0;
  for (int i = 0; i < 1000; ++i) {
    random_gaps.observe(t += gap(rng));
    EXPECT_FALSE(random_gaps.locked()) << "arrival " << i;
  }
  Cadence fast;
  for (int i = 0; i < 100; ++i) fast.observe(i * (Cadence::kMinPeriodNs / 2));
  EXPECT_FALSE(fast.locked());
}

TEST(Cadence, ADroppedArrivalKeepsTheLockANewRhythmIsLearnt) {
  Cadence c;
  std::int64_t t = 0;
  for (int i = 0; i < 20; ++i) c.observe(t += kMs);
  ASSERT_TRUE(c.locked());
  c.observe(t += 2 * kMs);  // a dropped frame: the next one is still due on the grid
  EXPECT_TRUE(c.locked());
  EXPECT_NEAR(c.period_ns(), static_cast<double>(kMs), 1000.0);
  EXPECT_EQ(c.expected_ns(), t + static_cast<std::int64_t>(c.period_ns()));

  int regained_after = -1;  // the camera switches to 3 ms
  bool lost = false;
  for (int i = 0; i < 40 && regained_after < 0; ++i) {
    c.observe(t += 3 * kMs);
    lost = lost || !c.locked();
    if (lost && c.locked()) regained_after = i + 1;
  }
  EXPECT_TRUE(lost);
  EXPECT_GT(regained_after, 0);
  EXPECT_NEAR(c.period_ns(), 3.0 * kMs, 0.05 * kMs);

  c.lose();  // an arrival of unknown time: nothing to expect until the next one
  EXPECT_FALSE(c.locked());
  c.observe(t += 7 * kMs);  // 1 ms off the 3 ms grid: late, the grid holds
  EXPECT_TRUE(c.locked());
  EXPECT_NEAR(static_cast<double>(c.expected_ns()), static_cast<double>(t + 2 * kMs), 0.1 * kMs);
  c.observe(t += 3 * kMs);  // late by as much again: the grid moved
  EXPECT_TRUE(c.locked());
  EXPECT_EQ(c.expected_ns(), t + static_cast<std::int64_t>(c.period_ns()));
}

TEST(Cadence, WindowOpensEarlierByHowLateSleepsWake) {
  Cadence c;
  std::int64_t t = 0;
  for (int i = 0; i < 20; ++i) c.observe(t += kMs);
  const std::int64_t open = c.window_open_ns();
  c.woke_late(80'000);
  EXPECT_EQ(c.window_open_ns(), open - 80'000);
  for (int i = 0; i < 200; ++i) c.woke_late(0);  // decays back
  EXPECT_GT(c.window_open_ns(), open - 10'000);
  c.woke_late(10 * kMs);  // never more than a quarter period
  EXPECT_GE(c.window_open_ns(), c.expected_ns() - c.guard_ns() - kMs / 4);
}

// A producer's timed sleep ends late now and then. The next arrival is still
// due on its grid: it must fall inside the next window (anchored on the late
// arrival, the window would open 120 − guard µs after it), and for a while the
// window stays open longer after the expected time, so a late one still finds
// the consumer spinning; on-time arrivals shrink it back.
TEST(Cadence, ALateArrivalKeepsTheGridAndWidensTheWindowAfterIt) {
  Cadence c;
  std::int64_t grid = 0;
  for (int i = 0; i < 20; ++i) c.observe(grid += kMs);
  ASSERT_TRUE(c.locked());
  const std::int64_t guard = c.guard_ns();
  EXPECT_EQ(c.window_close_ns(), grid + kMs + guard);
  c.observe((grid += kMs) + 120'000);
  ASSERT_TRUE(c.locked());
  EXPECT_LE(c.window_open_ns(), grid + kMs);
  EXPECT_GE(c.window_close_ns(), grid + kMs + 120'000);
  EXPECT_EQ(c.arrived_late_ns(), 120'000);
  for (int i = 0; i < 400; ++i) {
    const std::int64_t next = grid + kMs;
    EXPECT_LE(c.window_open_ns(), next) << "arrival " << i;
    EXPECT_GE(c.window_close_ns(), next) << "arrival " << i;
    c.observe(grid = next);
  }
  EXPECT_LT(c.arrived_late_ns(), 10'000);
}

// Arrivals that come earlier than the grid (the producer's clock moved): the
// first comes before its window, as any surprise does, and wakes the consumer;
// from the second on, every arrival falls inside its window again.
TEST(Cadence, AnEarlierGridIsFollowed) {
  Cadence c;
  std::int64_t t = 0;
  for (int i = 0; i < 20; ++i) c.observe(t += kMs);
  c.observe(t += kMs - 80'000);
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(c.locked());
    EXPECT_LE(c.window_open_ns(), t + kMs) << "arrival " << i;
    EXPECT_GE(c.window_close_ns(), t + kMs) << "arrival " << i;
    c.observe(t += kMs);
  }
  EXPECT_NEAR(static_cast<double>(c.expected_ns()), static_cast<double>(t + kMs), 5000.0);
}

// waits() tells how each wait ended: a pending ring is caught at once, a ring
// long after the spin has to wake the sleeper, no ring is a timeout.
TEST(Doorbell, CountsHowWaitsEnded) {
  Doorbell bell(50'000);
  bell.ring();
  EXPECT_TRUE(bell.wait_for(10 * kMs));
  EXPECT_FALSE(bell.wait_for(kMs));
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    bell.ring();
  });
  EXPECT_TRUE(bell.wait_for(2000 * kMs));
  late.join();
  const DoorbellWaits w = bell.waits();
  EXPECT_EQ(w.caught_spinning, 1u);
  EXPECT_EQ(w.timed_out, 1u);
  EXPECT_EQ(w.woken, 1u);
}

// The cadence learns when the producer rang, not when the consumer got round
// to looking: rings on a 2 ms grid, each taken 0-1 ms later (a consumer that
// was busy, or slow to wake), teach the doorbell's cadence what a cadence
// shown the ring times themselves learns. (Compared with that reference, not
// with the grid, so a loaded machine that holds this thread up changes both
// alike.) Learning from when the consumer looked gives another period, or none.
TEST(Doorbell, LearnsWhenTheProducerRangNotWhenTheConsumerLooked) {
  constexpr std::int64_t kPeriod = 2 * kMs;
  Doorbell bell;
  bell.follow_cadence(true);
  Cadence reference;
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int64_t> looks_late(0, kPeriod / 2);
  auto spin_until = [](std::int64_t t) {
    while (now_ns() < t) {
    }
  };
  // One ring first, not learnt from: the first run of this code faults its
  // pages in (tens of µs here), which would fall between the two stamps.
  bell.ring();
  ASSERT_TRUE(bell.wait_for(0));
  bell.cadence() = Cadence{};
  const std::int64_t t0 = now_ns();
  for (int k = 1; k <= Cadence::kLockIntervals + 4; ++k) {
    spin_until(t0 + k * kPeriod);
    reference.observe(now_ns());
    bell.ring();
    spin_until(now_ns() + looks_late(rng));
    ASSERT_TRUE(bell.wait_for(0)) << "ring " << k;
  }
  const Cadence& c = bell.cadence();
  ASSERT_GT(reference.period_ns(), 0.0);
  EXPECT_NEAR(c.period_ns(), reference.period_ns(), 0.01 * reference.period_ns());
  EXPECT_NEAR(c.jitter_ns(), reference.jitter_ns(), 0.01 * reference.period_ns());
  EXPECT_NEAR(static_cast<double>(c.expected_ns()), static_cast<double>(reference.expected_ns()), 0.01 * reference.period_ns());
}

// A cadence locked onto a grid of `period_ns` whose last arrival is now.
Cadence locked_cadence(std::int64_t period_ns) {
  Cadence c;
  const std::int64_t now = now_ns();
  for (int k = Cadence::kLockIntervals + 1; k >= 0; --k) c.observe(now - k * period_ns);
  return c;
}

// Unless asked, a doorbell does not follow the cadence it has learnt: locked
// onto a 200 ms grid, a wait spins its 100 µs and sleeps, so the ring due on
// the grid has to wake it (with the cadence followed it would find the waiter
// spinning).
TEST(DoorbellCadence, NotFollowedUnlessAsked) {
  Doorbell bell;
  EXPECT_FALSE(bell.follows_cadence());
  constexpr std::int64_t kPeriod = 200 * kMs;
  bell.cadence() = locked_cadence(kPeriod);
  ASSERT_TRUE(bell.cadence().locked());
  const std::int64_t due = bell.cadence().expected_ns();
  std::thread producer([&] {
    while (now_ns() < due) std::this_thread::sleep_for(std::chrono::microseconds(200));
    bell.ring();
  });
  EXPECT_TRUE(bell.wait_for(2000 * kMs));
  producer.join();
  EXPECT_EQ(bell.waits().woken, 1u);
  EXPECT_EQ(bell.waits().caught_spinning, 0u);
}

// Every ring on a 10 ms grid wakes the consumer by itself: none is swallowed
// or held back by the cadence's sleeps. The doorbell starts locked onto the
// grid (so the window path runs from the first ring) and goes on learning from
// what it sees. The producer rings again only once the consumer has seen the
// last ring (a ring due meanwhile waits for it), so on a loaded machine two
// rings never merge into one wake and the count is exact.
TEST(DoorbellCadence, PeriodicRingsEachWakeTheConsumer) {
#if defined(ARFLUID_TSAN) || defined(ARFLUID_ASAN)
  constexpr int kRings = 60;
#else
  constexpr int kRings = 100;
#endif
  constexpr std::int64_t kPeriod = 10 * kMs;
  Doorbell bell;
  bell.follow_cadence(true);
  std::atomic<int> rung{0}, seen_by_consumer{0};
  std::atomic<bool> lost{false};
  bell.cadence() = locked_cadence(kPeriod);
  ASSERT_TRUE(bell.cadence().locked());
  std::thread producer([&] {
    const std::int64_t t0 = now_ns();
    for (int k = 1; k <= kRings; ++k) {
      const std::int64_t t = t0 + k * kPeriod;
      while (now_ns() < t - 300'000) std::this_thread::sleep_for(std::chrono::microseconds(100));
      while (now_ns() < t) {
      }
      rung.fetch_add(1);
      bell.ring();
      const std::int64_t give_up = now_ns() + 2000 * kMs;
      while (seen_by_consumer.load() < k) {
        if (now_ns() > give_up) {
          lost = true;  // the ring never reached the consumer
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    }
  });
  int seen = 0, wakes = 0;
  while (seen < kRings && !lost) {
    if (bell.wait_for(100 * kMs)) {
      ++wakes;
      seen = rung.load();
      seen_by_consumer = seen;
    }
  }
  producer.join();
  EXPECT_FALSE(lost) << "ring " << seen + 1 << " did not wake the consumer within 2 s";
  EXPECT_EQ(seen, kRings);
  EXPECT_EQ(wakes, kRings);
}

// Locked onto a 20 ms grid whose next arrival is 20 ms away: a ring 2 ms from
// now wakes the waiter at once, not at the window; a wait with nothing rung
// ends at its 1 ms timeout although the window lies beyond it.
TEST(DoorbellCadence, EarlyRingsWakeAndTimeoutsHold) {
  Doorbell bell;
  bell.follow_cadence(true);
  bell.cadence() = locked_cadence(20 * kMs);
  const std::int64_t early_at = now_ns() + 2 * kMs;
  std::thread early([&] {
    while (now_ns() < early_at) std::this_thread::sleep_for(std::chrono::microseconds(100));
    bell.ring();
  });
  ASSERT_TRUE(bell.wait_for(500 * kMs));
  const std::int64_t woke_at = now_ns();
  early.join();
  EXPECT_LT(woke_at - early_at, 8 * kMs) << "an early ring waited for the cadence window";

  bell.cadence() = locked_cadence(20 * kMs);
  const std::int64_t start = now_ns();
  EXPECT_FALSE(bell.wait_for(kMs));
  EXPECT_LT(now_ns() - start, 8 * kMs);
}

}  // namespace
}  // namespace arfluid
