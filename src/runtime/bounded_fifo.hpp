// BoundedFifo: a lock-free multi-producer multi-consumer FIFO with an exact bound.
//
// Built on moodycamel::ConcurrentQueue. moodycamel has no hard capacity: its
// "capacity" is a count of pre-allocated 32-element blocks, and blocks belong
// to one producer at a time, so how many items fit depends on how many
// producers there are; `enqueue` allocates when blocks run out. Here
//   - the bound is exact: an atomic count of occupied slots is reserved (CAS)
//     before an item goes in and released after it comes out, so the queue
//     never holds more than `capacity()` items;
//   - blocks for the bound are allocated in the constructor (for the declared
//     numbers of token and token-less producers, with slack) and only
//     `try_enqueue`, which never allocates, is used: no allocation after
//     construction, apart from creating producer tokens. moodycamel hands a
//     producer a fresh block when the block after its tail is not yet empty;
//     a consumer preempted in the middle of a pop pins its block, so a
//     producer whose items keep flowing past it (drop-oldest evictions, other
//     consumers) can use up the slack. Such a push is refused, counted in
//     `starved()` and as a dropped item: the bound and the no-allocation
//     rule hold regardless;
//   - on full, the policy decides: kDropNewest rejects the incoming item,
//     kDropOldest evicts one queued item and then inserts. Both are counted.
// Order: moodycamel keeps FIFO order per producer (per producer token, or per
// thread without one), not across producers; "oldest" in kDropOldest means the
// head of some producer's sub-queue. A consumer sees each producer's items in
// the order that producer pushed them.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <concurrentqueue/concurrentqueue.h>

#include "runtime/cache_line.hpp"
#include "runtime/doorbell.hpp"

namespace arfluid {

// Index sizes large enough that no producer ever grows its block index for
// queues up to BoundedFifo's maximum capacity (growth would allocate).
struct FifoQueueTraits : moodycamel::ConcurrentQueueDefaultTraits {
  static const std::size_t BLOCK_SIZE = 32;
  static const std::size_t EXPLICIT_INITIAL_INDEX_SIZE = 64;
  static const std::size_t IMPLICIT_INITIAL_INDEX_SIZE = 64;
};

enum class OnFull : std::uint8_t {
  kDropNewest,  // the incoming item is rejected (try_push returns false)
  kDropOldest,  // one queued item is evicted, then the incoming item is inserted
};

// How many producers will push, so that enough blocks are pre-allocated.
struct FifoProducers {
  std::size_t with_token = 1;     // threads pushing through a Producer token
  std::size_t without_token = 0;  // threads pushing with plain try_push(item)
};

template <typename T, typename Traits = FifoQueueTraits>
class BoundedFifo {
  static_assert(std::is_nothrow_move_constructible_v<T> && std::is_nothrow_move_assignable_v<T>,
                "BoundedFifo's hot paths are noexcept: T must move without throwing");

 public:
  using Queue = moodycamel::ConcurrentQueue<T, Traits>;
  static constexpr std::size_t kBlockSize = Traits::BLOCK_SIZE;
  // Each producer must fit its blocks in its initial block index.
  static constexpr std::size_t kMaxCapacity =
      kBlockSize * (std::min(Traits::EXPLICIT_INITIAL_INDEX_SIZE, Traits::IMPLICIT_INITIAL_INDEX_SIZE) - 2);

  // A producer's own sub-queue: faster than token-less pushes, and its items
  // keep their order. One thread at a time may use a token.
  class Producer {
   public:
    explicit Producer(BoundedFifo& fifo) : fifo_(&fifo), token_(fifo.queue_) {}
    BoundedFifo& fifo() const noexcept { return *fifo_; }

   private:
    friend class BoundedFifo;
    BoundedFifo* fifo_;
    moodycamel::ProducerToken token_;
  };

  // Speeds up a consumer that pops often; one thread at a time.
  class Consumer {
   public:
    explicit Consumer(BoundedFifo& fifo) : fifo_(&fifo), token_(fifo.queue_) {}
    BoundedFifo& fifo() const noexcept { return *fifo_; }

   private:
    friend class BoundedFifo;
    BoundedFifo* fifo_;
    moodycamel::ConsumerToken token_;
  };

  enum class Push : std::uint8_t {
    kInserted,
    kInsertedEvictedOldest,
    kDropped,               // the incoming item was not inserted
    kDroppedEvictedOldest,  // an item was evicted, then no block was free: both gone
  };
  static constexpr bool inserted(Push p) noexcept { return p == Push::kInserted || p == Push::kInsertedEvictedOldest; }
  static constexpr bool evicted(Push p) noexcept {
    return p == Push::kInsertedEvictedOldest || p == Push::kDroppedEvictedOldest;
  }

  BoundedFifo(std::size_t capacity, OnFull on_full, FifoProducers producers = {})
      : queue_(blocks_needed(capacity, producers) * kBlockSize), capacity_(capacity), on_full_(on_full) {
    if (capacity == 0 || capacity > kMaxCapacity) {
      throw std::invalid_argument("BoundedFifo capacity must be in 1.." + std::to_string(kMaxCapacity) + ", not " +
                                  std::to_string(capacity));
    }
  }
  BoundedFifo(const BoundedFifo&) = delete;
  BoundedFifo& operator=(const BoundedFifo&) = delete;

  // Pushes `item`; on a full queue applies the policy. Whenever an item is
  // evicted (evicted(result)) it is moved into `*evicted` when given.
  Push push(Producer& p, T&& item, T* evicted = nullptr) noexcept {
    return push_impl([&](T&& v) { return queue_.try_enqueue(p.token_, std::move(v)); }, std::move(item), evicted);
  }
  Push push(T&& item, T* evicted = nullptr) noexcept {
    return push_impl([&](T&& v) { return queue_.try_enqueue(std::move(v)); }, std::move(item), evicted);
  }
  // True when `item` went in (possibly after evicting an older one).
  bool try_push(Producer& p, T&& item) noexcept { return inserted(push(p, std::move(item))); }
  bool try_push(T&& item) noexcept { return inserted(push(std::move(item))); }

  bool try_pop(T& out) noexcept { return finish_pop(queue_.try_dequeue(out)); }
  bool try_pop(Consumer& c, T& out) noexcept { return finish_pop(queue_.try_dequeue(c.token_, out)); }

  // Pops up to `max` items into out[0..n) (each producer's in order); returns n.
  // One pass over moodycamel's blocks instead of one per item.
  std::size_t try_pop_bulk(Consumer& c, T* out, std::size_t max) noexcept {
    const std::size_t n = queue_.try_dequeue_bulk(c.token_, out, max);
    if (n > 0) {
      hot_.occupied.fetch_sub(static_cast<std::int64_t>(n), std::memory_order_acq_rel);
      counters_.popped.fetch_add(n, std::memory_order_relaxed);
    }
    return n;
  }

  // Pops every queued item, returns how many (for a stage that discards on stop).
  std::size_t clear() noexcept {
    std::size_t n = 0;
    T item;
    while (try_pop(item)) ++n;
    return n;
  }

  // Rung after every insert, so a consumer stage can sleep until there is work.
  void connect(Doorbell* consumer) noexcept { doorbell_ = consumer; }

  std::size_t capacity() const noexcept { return capacity_; }
  OnFull on_full() const noexcept { return on_full_; }
  // Occupied slots, including items being inserted or removed right now.
  std::size_t size() const noexcept { return static_cast<std::size_t>(hot_.occupied.load(std::memory_order_acquire)); }
  // What moodycamel itself holds (approximate while in use; for tests).
  std::size_t queued_approx() const noexcept { return queue_.size_approx(); }
  std::uint64_t pushed() const noexcept { return counters_.pushed.load(std::memory_order_relaxed); }
  std::uint64_t popped() const noexcept { return counters_.popped.load(std::memory_order_relaxed); }
  // Incoming items not inserted: the queue stayed full (kDropNewest, or
  // kDropOldest losing every eviction race), or no block was free (starved).
  std::uint64_t dropped_newest() const noexcept { return counters_.dropped_newest.load(std::memory_order_relaxed); }
  std::uint64_t evicted_oldest() const noexcept { return counters_.evicted_oldest.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_newest() + evicted_oldest(); }
  // Pushes refused by moodycamel for want of a free block (also in dropped_newest).
  std::uint64_t starved() const noexcept { return counters_.starved.load(std::memory_order_relaxed); }

 private:
  // Blocks for the worst case: each token producer keeps the blocks it has
  // used (up to ceil(cap/B)+1: one partly read, one partly written); token-less
  // producers return emptied blocks to moodycamel's shared free list and
  // share ceil(cap/B)+1 plus two partial blocks each. Blocks on their way
  // back to that free list are briefly unavailable, so the total is doubled
  // (measured: without the slack, token-less pushes under contention starve).
  static std::size_t blocks_needed(std::size_t capacity, FifoProducers p) noexcept {
    const std::size_t per_queue = (capacity + kBlockSize - 1) / kBlockSize + 1;
    return 2 * (per_queue * p.with_token + per_queue + 2 * p.without_token) + 8;
  }

  bool reserve_slot() noexcept {
    std::int64_t n = hot_.occupied.load(std::memory_order_relaxed);
    while (n < static_cast<std::int64_t>(capacity_)) {
      if (hot_.occupied.compare_exchange_weak(n, n + 1, std::memory_order_acq_rel, std::memory_order_relaxed)) {
        return true;
      }
    }
    return false;
  }

  template <typename Enqueue>
  Push push_impl(Enqueue&& enqueue, T&& item, T* evicted) noexcept {
    // A full queue can empty under us (consumers) or fill again (producers),
    // so retry a few times; a queue that stays full through them all drops
    // the incoming item, whatever the policy.
    for (int attempt = 0; attempt < 8; ++attempt) {
      if (reserve_slot()) return finish_push(enqueue(std::move(item)), Push::kInserted);
      if (on_full_ == OnFull::kDropNewest) break;
      T old;
      if (queue_.try_dequeue(old)) {
        // The evicted item's slot passes straight to the new one: the count
        // of occupied slots never changes, so no other producer can take it.
        counters_.evicted_oldest.fetch_add(1, std::memory_order_relaxed);
        if (evicted != nullptr) *evicted = std::move(old);
        return finish_push(enqueue(std::move(item)), Push::kInsertedEvictedOldest);
      }
    }
    counters_.dropped_newest.fetch_add(1, std::memory_order_relaxed);
    return Push::kDropped;
  }

  Push finish_push(bool enqueued, Push how) noexcept {
    if (!enqueued) {  // no free block
      hot_.occupied.fetch_sub(1, std::memory_order_acq_rel);
      counters_.dropped_newest.fetch_add(1, std::memory_order_relaxed);
      counters_.starved.fetch_add(1, std::memory_order_relaxed);
      return how == Push::kInserted ? Push::kDropped : Push::kDroppedEvictedOldest;
    }
    counters_.pushed.fetch_add(1, std::memory_order_relaxed);
    if (doorbell_ != nullptr) doorbell_->ring();
    return how;
  }

  bool finish_pop(bool got) noexcept {
    if (got) {
      hot_.occupied.fetch_sub(1, std::memory_order_acq_rel);
      counters_.popped.fetch_add(1, std::memory_order_relaxed);
    }
    return got;
  }

  Queue queue_;
  const std::size_t capacity_;
  const OnFull on_full_;
  Doorbell* doorbell_ = nullptr;

  // Every push and pop touches the occupancy: its own line.
  struct alignas(kCacheLineBytes) Hot {
    std::atomic<std::int64_t> occupied{0};
  };
  static_assert(sizeof(Hot) == kCacheLineBytes);
  Hot hot_;

  // Statistics, read by monitors. Producers write the first line, consumers
  // the second, so the two sides do not bounce one line between them.
  struct alignas(kCacheLineBytes) Counters {
    std::atomic<std::uint64_t> pushed{0};
    std::atomic<std::uint64_t> dropped_newest{0};
    std::atomic<std::uint64_t> evicted_oldest{0};
    std::atomic<std::uint64_t> starved{0};
    alignas(kCacheLineBytes) std::atomic<std::uint64_t> popped{0};
  };
  static_assert(sizeof(Counters) == 2 * kCacheLineBytes);
  Counters counters_;
};

}  // namespace arfluid
