// BoundedFifo: exact bound, both full policies, counted drops, per-producer
// order, and no allocation after construction, under many producers and
// consumers with random delays.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include "runtime/bounded_fifo.hpp"

namespace arfluid {
namespace {

#if defined(ARFLUID_TSAN) || defined(ARFLUID_ASAN)
constexpr int kItemsPerProducer = 4000;
#else
constexpr int kItemsPerProducer = 30000;
#endif

struct Item {
  std::int32_t producer = -1;
  std::int32_t seq = -1;
};

// Counts every allocation moodycamel makes for the queues that use it.
std::atomic<std::int64_t> g_allocations{0};
struct CountingTraits : FifoQueueTraits {
  static void* malloc(std::size_t n) {
    g_allocations.fetch_add(1);
    return std::malloc(n);
  }
  static void free(void* p) { std::free(p); }
};

TEST(BoundedFifo, DropNewestRejectsWhenFullAndCountsIt) {
  BoundedFifo<int> q(5, OnFull::kDropNewest);
  BoundedFifo<int>::Producer p(q);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(q.try_push(p, int{i}));
  EXPECT_FALSE(q.try_push(p, 99));
  EXPECT_FALSE(q.try_push(100));
  EXPECT_EQ(q.size(), 5u);
  EXPECT_EQ(q.dropped_newest(), 2u);
  EXPECT_EQ(q.evicted_oldest(), 0u);
  int v = -1;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(q.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.try_pop(v));
  EXPECT_EQ(q.pushed(), 5u);
  EXPECT_EQ(q.popped(), 5u);
}

TEST(BoundedFifo, DropOldestEvictsThenInserts) {
  BoundedFifo<int> q(4, OnFull::kDropOldest);
  BoundedFifo<int>::Producer p(q);
  int evicted = -1;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(q.push(p, int{i}, &evicted), BoundedFifo<int>::Push::kInserted);
  for (int i = 4; i < 10; ++i) {
    EXPECT_EQ(q.push(p, int{i}, &evicted), BoundedFifo<int>::Push::kInsertedEvictedOldest);
    EXPECT_EQ(evicted, i - 4);
  }
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(q.evicted_oldest(), 6u);
  BoundedFifo<int>::Consumer c(q);
  int v = -1;
  for (int i = 6; i < 10; ++i) {
    ASSERT_TRUE(q.try_pop(c, v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.try_pop(c, v));
}

TEST(BoundedFifo, BulkPopKeepsOrderAndCounts) {
  BoundedFifo<int> q(100, OnFull::kDropNewest);
  BoundedFifo<int>::Producer p(q);
  BoundedFifo<int>::Consumer c(q);
  for (int i = 0; i < 70; ++i) ASSERT_TRUE(q.try_push(p, int{i}));
  int out[64];
  ASSERT_EQ(q.try_pop_bulk(c, out, 64), 64u);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(out[i], i);
  EXPECT_EQ(q.size(), 6u);
  EXPECT_EQ(q.try_pop_bulk(c, out, 64), 6u);
  EXPECT_EQ(out[5], 69);
  EXPECT_EQ(q.try_pop_bulk(c, out, 64), 0u);
  EXPECT_EQ(q.popped(), 70u);
  EXPECT_EQ(q.size(), 0u);
}

TEST(BoundedFifo, RejectsCapacitiesItCannotPreallocate) {
  EXPECT_THROW(BoundedFifo<int>(0, OnFull::kDropNewest), std::invalid_argument);
  EXPECT_THROW(BoundedFifo<int>(BoundedFifo<int>::kMaxCapacity + 1, OnFull::kDropNewest), std::invalid_argument);
  BoundedFifo<int> biggest(BoundedFifo<int>::kMaxCapacity, OnFull::kDropNewest);
  BoundedFifo<int>::Producer p(biggest);
  for (std::size_t i = 0; i < BoundedFifo<int>::kMaxCapacity; ++i) ASSERT_TRUE(biggest.try_push(p, 1));
  EXPECT_FALSE(biggest.try_push(p, 1));
}

// The bound is exact across producers: moodycamel alone would take more
// (each producer has its own blocks).
TEST(BoundedFifo, BoundIsExactAcrossProducers) {
  constexpr std::size_t kCap = 37;
  BoundedFifo<int> q(kCap, OnFull::kDropNewest, {4, 2});
  std::vector<std::thread> threads;
  std::atomic<int> accepted{0};
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([&, t] {
      std::unique_ptr<BoundedFifo<int>::Producer> p;
      if (t < 4) p = std::make_unique<BoundedFifo<int>::Producer>(q);
      for (int i = 0; i < 100; ++i) accepted += p ? q.try_push(*p, int{i}) : q.try_push(int{i});
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(accepted.load(), static_cast<int>(kCap));
  EXPECT_EQ(q.size(), kCap);
  EXPECT_EQ(q.queued_approx(), kCap);
  EXPECT_EQ(q.dropped_newest(), 600u - kCap);
}

TEST(BoundedFifo, NeverAllocatesAfterConstruction) {
  BoundedFifo<Item, CountingTraits> q(100, OnFull::kDropOldest, {2, 1});
  BoundedFifo<Item, CountingTraits>::Producer p0(q), p1(q);
  Item out;
  q.push(Item{});  // this thread's token-less producer is created on its first push
  q.try_pop(out);
  const std::int64_t after_setup = g_allocations.load();
  // Many wraps of every producer's blocks, with the queue full, half full, empty.
  for (int round = 0; round < 200; ++round) {
    for (int i = 0; i < 150; ++i) {
      q.push(i % 3 == 0 ? p0 : p1, Item{0, i});
      if (i % 3 == 2) q.push(Item{2, i});
    }
    for (int i = 0; i < (round % 2 == 0 ? 100 : 60); ++i) q.try_pop(out);
  }
  EXPECT_EQ(g_allocations.load(), after_setup);
}

void stress(OnFull policy, std::size_t capacity, int kPlainProducers) {
  constexpr int kTokenProducers = 3;
  const int kProducers = kTokenProducers + kPlainProducers;
  constexpr int kConsumers = 3;
  BoundedFifo<Item> q(capacity, policy, {kTokenProducers, static_cast<std::size_t>(kPlainProducers)});

  // Every item ends in exactly one of: consumed, rejected (drop newest), evicted.
  std::vector<std::vector<std::atomic<std::uint8_t>>> fate(static_cast<std::size_t>(kProducers));
  for (auto& f : fate) f = std::vector<std::atomic<std::uint8_t>>(kItemsPerProducer);
  std::atomic<int> producers_done{0};
  std::atomic<bool> order_ok{true};

  auto random_pause = [](std::mt19937& rng) {
    const unsigned r = rng() % 512;
    if (r == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 200));
    else if (r < 8) std::this_thread::yield();
  };

  std::vector<std::thread> threads;
  for (int p = 0; p < kProducers; ++p) {
    threads.emplace_back([&, p] {
      std::mt19937 rng(1234 + p);
      std::unique_ptr<BoundedFifo<Item>::Producer> token;
      if (p < kTokenProducers) token = std::make_unique<BoundedFifo<Item>::Producer>(q);
      for (int i = 0; i < kItemsPerProducer; ++i) {
        Item evicted;
        const auto r = token ? q.push(*token, Item{p, i}, &evicted) : q.push(Item{p, i}, &evicted);
        if (!BoundedFifo<Item>::inserted(r)) fate[p][i].fetch_add(1);
        if (BoundedFifo<Item>::evicted(r)) fate[evicted.producer][evicted.seq].fetch_add(1);
        random_pause(rng);
      }
      producers_done.fetch_add(1);
    });
  }
  for (int c = 0; c < kConsumers; ++c) {
    threads.emplace_back([&, c] {
      std::mt19937 rng(99 + c);
      std::unique_ptr<BoundedFifo<Item>::Consumer> token;
      if (c % 2 == 0) token = std::make_unique<BoundedFifo<Item>::Consumer>(q);
      std::vector<int> last(static_cast<std::size_t>(kProducers), -1);
      Item it;
      for (;;) {
        const bool got = token ? q.try_pop(*token, it) : q.try_pop(it);
        if (!got) {
          if (producers_done.load() == kProducers && q.size() == 0) break;
          std::this_thread::yield();
          continue;
        }
        if (it.seq <= last[it.producer]) order_ok = false;
        last[it.producer] = it.seq;
        fate[it.producer][it.seq].fetch_add(1);
        random_pause(rng);
      }
    });
  }
  for (auto& t : threads) t.join();

  EXPECT_TRUE(order_ok) << "a consumer saw a producer's items out of order";
  std::uint64_t consumed_or_dropped = 0;
  for (int p = 0; p < kProducers; ++p) {
    for (int i = 0; i < kItemsPerProducer; ++i) {
      ASSERT_EQ(fate[p][i].load(), 1) << "item " << p << ":" << i << " lost or duplicated";
      ++consumed_or_dropped;
    }
  }
  const std::uint64_t total = static_cast<std::uint64_t>(kProducers) * kItemsPerProducer;
  EXPECT_EQ(consumed_or_dropped, total);
  EXPECT_EQ(q.popped() + q.dropped(), total);
  // Pushes refused for want of a block (a consumer preempted mid-pop pins
  // one) are counted drops, included above; recorded here to watch them.
  ::testing::Test::RecordProperty("starved", static_cast<int>(q.starved()));
  EXPECT_EQ(q.pushed(), q.popped() + q.evicted_oldest());
  EXPECT_GT(q.popped(), 0u);
}

TEST(BoundedFifo, ManyProducersAndConsumersDropNewest) {
  stress(OnFull::kDropNewest, 64, 0);
  stress(OnFull::kDropNewest, 64, 2);
}
TEST(BoundedFifo, ManyProducersAndConsumersDropOldest) {
  stress(OnFull::kDropOldest, 64, 0);
  stress(OnFull::kDropOldest, 64, 2);
}
TEST(BoundedFifo, TinyQueueUnderContention) {
  stress(OnFull::kDropOldest, 1, 2);
  stress(OnFull::kDropNewest, 2, 2);
}

}  // namespace
}  // namespace arfluid
