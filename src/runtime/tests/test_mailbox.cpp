// Mailbox: newest wins, sequence numbers tell new from seen, overwritten values
// are counted, and a value never tears with writer and reader going full speed.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include "runtime/mailbox.hpp"

namespace arfluid {
namespace {

#if defined(ARFLUID_TSAN) || defined(ARFLUID_ASAN)
constexpr std::uint64_t kPublishes = 30000;
#else
constexpr std::uint64_t kPublishes = 400000;
#endif

TEST(Mailbox, NewestWinsAndSequenceTellsNewFromSeen) {
  Mailbox<int> box(-1);
  EXPECT_FALSE(box.update());
  EXPECT_EQ(box.front(), -1);
  EXPECT_EQ(box.front_seq(), 0u);

  EXPECT_EQ(box.publish(10), 1u);
  EXPECT_TRUE(box.update());
  EXPECT_EQ(box.front(), 10);
  EXPECT_EQ(box.front_seq(), 1u);
  EXPECT_FALSE(box.update()) << "the same value must not read as new twice";
  EXPECT_EQ(box.front(), 10);

  box.publish(11);
  box.publish(12);
  box.publish(13);
  int v = 0;
  EXPECT_TRUE(box.try_read(v));
  EXPECT_EQ(v, 13);
  EXPECT_EQ(box.front_seq(), 4u);
  EXPECT_EQ(box.published(), 4u);
  EXPECT_EQ(box.overwritten(), 2u);  // 11 and 12 were never read
  EXPECT_FALSE(box.try_read(v));
}

TEST(Mailbox, WritesInPlaceWithoutAllocating) {
  Mailbox<std::vector<float>> box(std::vector<float>(1000, 0.0f));
  const float* slots[3];
  for (int i = 0; i < 3; ++i) {
    slots[i] = box.back().data();
    box.back()[0] = static_cast<float>(i);
    box.publish();
    box.update();
  }
  // The three buffers are reused in turn; none was reallocated.
  for (int i = 0; i < 30; ++i) {
    const float* p = box.back().data();
    EXPECT_TRUE(p == slots[0] || p == slots[1] || p == slots[2]);
    box.publish();
    if (i % 2) box.update();
  }
}

// A value is 32 copies of one counter: a torn read would mix two counters.
struct Wide {
  std::array<std::uint64_t, 32> v{};
};

TEST(Mailbox, NeverTearsUnderConcurrency) {
  Mailbox<Wide> box;
  std::atomic<bool> done{false};
  std::atomic<bool> torn{false}, backwards{false};
  std::uint64_t new_reads = 0;

  std::thread reader([&] {
    std::mt19937 rng(7);
    std::uint64_t last_seq = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      if (box.update()) {
        ++new_reads;
        const Wide& w = box.front();
        for (std::uint64_t x : w.v) {
          if (x != w.v[0]) torn = true;
        }
        if (w.v[0] != box.front_seq()) torn = true;
        if (box.front_seq() <= last_seq) backwards = true;
        last_seq = box.front_seq();
      }
      if (finished) break;
      if (rng() % 64 == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 50));
    }
  });
  std::mt19937 rng(3);
  for (std::uint64_t i = 1; i <= kPublishes; ++i) {
    Wide& w = box.back();
    for (auto& x : w.v) x = i;
    box.publish();
    if (rng() % 1024 == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 100));
  }
  done.store(true, std::memory_order_release);
  reader.join();

  EXPECT_FALSE(torn) << "the reader saw a value mixed from two publishes";
  EXPECT_FALSE(backwards) << "the reader saw sequence numbers go backwards";
  EXPECT_EQ(box.published(), kPublishes);
  // The reader's last update() ran after the final publish: nothing pending.
  EXPECT_EQ(new_reads + box.overwritten(), kPublishes);
  EXPECT_EQ(box.front_seq(), kPublishes);
  EXPECT_GT(new_reads, 0u);
}

}  // namespace
}  // namespace arfluid
