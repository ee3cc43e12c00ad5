// BufferPool: buffers come back when the last handle goes, on any thread; an
// exhausted pool refuses instead of allocating.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "runtime/bounded_fifo.hpp"
#include "runtime/buffer_pool.hpp"

namespace arfluid {
namespace {

TEST(BufferPool, RefusesWhenExhaustedAndRecycles) {
  BufferPool<std::vector<int>> pool(2, [](std::vector<int>& v) { v.assign(16, 7); });
  auto a = pool.try_acquire();
  auto b = pool.try_acquire();
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(pool.try_acquire());
  EXPECT_EQ(pool.in_use(), 2u);
  auto a2 = a;  // a copy keeps the buffer out of the pool
  a.reset();
  EXPECT_FALSE(pool.try_acquire());
  a2.reset();
  auto c = pool.try_acquire();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->size(), 16u);  // prepared once, reused as is
}

TEST(BufferPool, HandlesReleasedInsideAQueueOnAnotherThread) {
  using Pool = BufferPool<std::vector<int>>;
  Pool pool(8, [](std::vector<int>& v) { v.resize(64); });
  BoundedFifo<Pool::Handle> q(4, OnFull::kDropOldest);
  std::thread consumer([&] {
    Pool::Handle h;
    int seen = 0;
    while (seen < 2000) {
      if (q.try_pop(h)) {
        for (int x : *h) ASSERT_EQ(x, (*h)[0]);  // the writer finished before handing over
        h.reset();
        ++seen;
      } else {
        std::this_thread::yield();
      }
      if (q.evicted_oldest() + static_cast<std::uint64_t>(seen) >= 2000) break;
    }
  });
  for (int i = 0; i < 2000;) {
    Pool::Handle h = pool.try_acquire();
    if (!h) {
      std::this_thread::yield();
      continue;
    }
    for (int& x : *h) x = i;
    q.try_push(std::move(h));  // an evicted handle is destroyed inside push
    ++i;
  }
  consumer.join();
  q.clear();
  EXPECT_EQ(pool.in_use(), 0u);
}

}  // namespace
}  // namespace arfluid
