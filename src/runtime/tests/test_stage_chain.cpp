// Stage and Pipeline: a four-stage chain moves 100 000 items through random
// stalls, and starts and stops 1 000 times at random moments by either stop
// policy, never deadlocking, never losing an item it did not count as dropped.
#include <gtest/gtest.h>

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "runtime/bounded_fifo.hpp"
#include "runtime/pipeline.hpp"
#include "runtime/stage.hpp"

namespace arfluid {
namespace {

#if defined(ARFLUID_TSAN)
constexpr int kStartStops = 300;
#else
constexpr int kStartStops = 1000;
#endif
constexpr std::int64_t kItems = 100000;
constexpr std::int64_t kMaxItems = std::int64_t{1} << 22;

// Random stalls: now and then a stage sleeps or yields mid-item.
void maybe_stall(std::mt19937& rng) {
  const unsigned r = rng() % 2048;
  if (r == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 400));
  else if (r < 20) std::this_thread::yield();
}

// source -> q1 -> relay a -> q2 -> relay b -> q3 -> sink. Every item's fate is
// recorded once: delivered, rejected by a full queue, evicted, or discarded.
struct Chain {
  explicit Chain(std::int64_t limit, bool source_waits_when_full)
      : limit(limit), waits_when_full(source_waits_when_full), fate(static_cast<std::size_t>(limit)) {
    q1.connect(&a.doorbell());
    q2.connect(&b.doorbell());
    q3.connect(&sink.doorbell());
    pipeline.add(source);
    pipeline.add(a);
    pipeline.add(b);
    pipeline.add(sink);
  }

  void mark(std::int64_t seq) { fate[static_cast<std::size_t>(seq)].fetch_add(1, std::memory_order_relaxed); }

  bool source_body(StageContext& ctx) {
    if (ctx.stopping() || next >= limit) return false;
    maybe_stall(rng_source);
    if (!q1.try_push(p1(), std::int64_t{next})) {
      if (waits_when_full) return true;  // back-pressure: try the same item again
      mark(next);
      ctx.count_dropped();
    } else {
      ctx.count_out();
    }
    ++next;
    return true;
  }

  template <typename InQ, typename OutQ>
  bool relay(StageContext& ctx, InQ& in, OutQ& out, std::unique_ptr<typename OutQ::Producer>& token,
             std::mt19937& rng) {
    std::int64_t v;
    if (!in.try_pop(v)) return false;
    ctx.count_in();
    maybe_stall(rng);
    if (!token) token = std::make_unique<typename OutQ::Producer>(out);
    std::int64_t evicted = -1;
    const auto r = out.push(*token, std::move(v), &evicted);
    if (OutQ::evicted(r)) mark(evicted);
    if (OutQ::inserted(r)) {
      ctx.count_out();
    } else {
      mark(v);
      ctx.count_dropped();
    }
    return true;
  }

  bool sink_body(StageContext& ctx) {
    std::int64_t v;
    if (!q3.try_pop(v)) return false;
    ctx.count_in();
    if (v <= last_delivered) out_of_order = true;
    last_delivered = v;
    maybe_stall(rng_sink);
    mark(v);
    ++delivered;
    return true;
  }

  template <typename Q>
  std::uint64_t discard(Q& q) {
    std::uint64_t n = 0;
    std::int64_t v;
    while (q.try_pop(v)) {
      mark(v);
      ++n;
    }
    return n;
  }

  BoundedFifo<std::int64_t>::Producer& p1() {
    if (!p1_) p1_ = std::make_unique<BoundedFifo<std::int64_t>::Producer>(q1);
    return *p1_;
  }

  const std::int64_t limit;
  const bool waits_when_full;
  std::vector<std::atomic<std::uint8_t>> fate;
  std::int64_t next = 0;                 // source thread
  std::int64_t last_delivered = -1;      // sink thread
  std::uint64_t delivered = 0;           // sink thread
  bool out_of_order = false;             // sink thread
  std::mt19937 rng_source{1}, rng_a{2}, rng_b{3}, rng_sink{4};

  BoundedFifo<std::int64_t> q1{64, OnFull::kDropNewest};
  BoundedFifo<std::int64_t> q2{64, OnFull::kDropOldest};
  BoundedFifo<std::int64_t> q3{16, OnFull::kDropNewest};
  std::unique_ptr<BoundedFifo<std::int64_t>::Producer> p1_, p2_, p3_;

  Stage source{{"test-source", StopPolicy::kDrain, 1'000'000'000, 1'000'000},
               [this](StageContext& c) { return source_body(c); }};
  Stage a{{"test-relay-a"}, [this](StageContext& c) { return relay(c, q1, q2, p2_, rng_a); },
          [this] { return discard(q1); }};
  Stage b{{"test-relay-b"}, [this](StageContext& c) { return relay(c, q2, q3, p3_, rng_b); },
          [this] { return discard(q2); }};
  Stage sink{{"test-sink"}, [this](StageContext& c) { return sink_body(c); }, [this] { return discard(q3); }};
  Pipeline pipeline;
};

// Fails the test run if one start/stop cycle hangs, instead of waiting for ctest.
class Watchdog {
 public:
  explicit Watchdog(int seconds) : seconds_(seconds), thread_([this] { watch(); }) {}
  ~Watchdog() {
    done_ = true;
    thread_.join();
  }
  void pet() { beats_.fetch_add(1); }

 private:
  void watch() {
    std::uint64_t last = beats_.load();
    auto since = std::chrono::steady_clock::now();
    while (!done_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::uint64_t b = beats_.load();
      if (b != last) {
        last = b;
        since = std::chrono::steady_clock::now();
      } else if (std::chrono::steady_clock::now() - since > std::chrono::seconds(seconds_)) {
        std::fprintf(stderr, "deadlock: no start/stop progress for %d s\n", seconds_);
        std::abort();
      }
    }
  }
  int seconds_;
  std::atomic<bool> done_{false};
  std::atomic<std::uint64_t> beats_{0};
  std::thread thread_;
};

void expect_every_item_accounted(Chain& c, std::int64_t produced) {
  for (std::int64_t i = 0; i < produced; ++i) {
    ASSERT_EQ(c.fate[static_cast<std::size_t>(i)].load(), 1) << "item " << i << " lost or counted twice";
  }
  for (std::int64_t i = produced; i < c.limit; ++i) ASSERT_EQ(c.fate[static_cast<std::size_t>(i)].load(), 0);
  // The counters tell the same story as the per-item record.
  const std::uint64_t dropped = c.source.counters().dropped + c.a.counters().dropped + c.b.counters().dropped +
                                c.sink.counters().dropped + c.q1.evicted_oldest() + c.q2.evicted_oldest() +
                                c.q3.evicted_oldest();
  EXPECT_EQ(c.sink.counters().in + dropped, static_cast<std::uint64_t>(produced));
  EXPECT_EQ(c.q1.size() + c.q2.size() + c.q3.size(), 0u);
  EXPECT_FALSE(c.out_of_order);
}

TEST(StageChain, HundredThousandItemsThroughRandomStalls) {
  Chain c(kItems, true);
  Watchdog dog(30);
  c.pipeline.start();
  while (c.source.counters().out < static_cast<std::uint64_t>(kItems)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    dog.pet();
  }
  c.pipeline.stop();  // drain: everything queued reaches the sink or is counted
  EXPECT_FALSE(c.pipeline.failed());
  expect_every_item_accounted(c, kItems);
  EXPECT_EQ(c.source.counters().out, static_cast<std::uint64_t>(kItems));
  EXPECT_GT(c.delivered, 0u);
  EXPECT_GT(c.sink.counters().busy_ns, 0);
}

TEST(StageChain, StartsAndStopsAtAnyMomentWithoutDeadlockOrLoss) {
  Chain c(kMaxItems, false);
  Watchdog dog(10);
  std::mt19937 rng(2024);
  int drains = 0, discards = 0;
  for (int cycle = 0; cycle < kStartStops; ++cycle) {
    c.pipeline.start();
    const unsigned r = rng() % 8;
    if (r == 1) std::this_thread::yield();
    else if (r > 1) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 500));
    const StopPolicy policy = rng() % 2 ? StopPolicy::kDrain : StopPolicy::kDiscard;
    (policy == StopPolicy::kDrain ? drains : discards)++;
    c.pipeline.stop(policy);
    ASSERT_EQ(c.q1.size() + c.q2.size() + c.q3.size(), 0u) << "cycle " << cycle << " left items queued";
    for (Stage* s : c.pipeline.stages()) ASSERT_FALSE(s->running());
    dog.pet();
  }
  EXPECT_FALSE(c.pipeline.failed());
  EXPECT_GT(drains, 0);
  EXPECT_GT(discards, 0);
  ASSERT_LT(c.next, kMaxItems) << "test sized wrongly: the source ran out of items";
  expect_every_item_accounted(c, c.next);
}

TEST(Stage, NamesItsThreadAndReportsFailure) {
  std::atomic<bool> named{false};
  Stage s({"arfluid-named-stage-long"}, [&](StageContext& ctx) -> bool {
    char name[32] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    named = std::string(name) == "arfluid-named-s";  // the OS keeps 15 characters
    if (!ctx.stopping()) throw std::runtime_error("camera vanished");
    return false;
  });
  s.start();
  while (!s.failed()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  s.stop();
  EXPECT_TRUE(named);
  EXPECT_THROW(s.rethrow_if_failed(), std::runtime_error);
}

TEST(Stage, SleepUntilWakesEarlyOnStop) {
  Stage s({"sleeper"}, [](StageContext& ctx) { return ctx.sleep_until(now_ns() + 60'000'000'000); });
  s.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::int64_t t = now_ns();
  s.stop();
  EXPECT_LT(now_ns() - t, 5'000'000'000) << "stop waited for the sleep";
}

}  // namespace
}  // namespace arfluid
