// BufferPool: a fixed set of pre-allocated buffers handed out by reference count.
//
// Big per-frame data (a camera image) is not copied from stage to stage and not
// allocated per frame: the source takes a free buffer from the pool, fills it
// and passes a `Handle` on through the queues; the buffer returns to the pool
// when the last handle goes, on whichever thread that is, including inside a
// queue that evicts it. A pool with no free buffer refuses (`try_acquire`
// returns an empty handle), as a camera with every buffer in flight drops the
// frame. Lock-free: acquiring is a CAS 0 -> 1 on a slot's count; releasing is
// an acq_rel decrement, so everything the last holder did with the buffer
// happens before the next writer's first touch.
#pragma once

#include <atomic>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>

#include "runtime/cache_line.hpp"

namespace arfluid {

template <typename T>
class BufferPool {
  struct alignas(kCacheLineBytes) Slot {
    std::atomic<std::int32_t> refs{0};
    T value{};
  };

 public:
  class Handle {
   public:
    Handle() noexcept = default;
    Handle(const Handle& o) noexcept : slot_(o.slot_) {
      if (slot_ != nullptr) slot_->refs.fetch_add(1, std::memory_order_relaxed);
    }
    Handle(Handle&& o) noexcept : slot_(std::exchange(o.slot_, nullptr)) {}
    Handle& operator=(Handle o) noexcept {
      std::swap(slot_, o.slot_);
      return *this;
    }
    ~Handle() { reset(); }

    void reset() noexcept {
      if (slot_ != nullptr) slot_->refs.fetch_sub(1, std::memory_order_acq_rel);
      slot_ = nullptr;
    }
    explicit operator bool() const noexcept { return slot_ != nullptr; }
    T& operator*() const noexcept { return slot_->value; }
    T* operator->() const noexcept { return &slot_->value; }

   private:
    friend class BufferPool;
    explicit Handle(Slot* s) noexcept : slot_(s) {}
    Slot* slot_ = nullptr;
  };

  // `init` prepares each buffer once (e.g. sizes an image); it runs here only.
  BufferPool(std::size_t count, const std::function<void(T&)>& init) : slots_(new Slot[count]), count_(count) {
    for (std::size_t i = 0; i < count_; ++i) init(slots_[i].value);
  }
  explicit BufferPool(std::size_t count) : BufferPool(count, [](T&) {}) {}
  BufferPool(const BufferPool&) = delete;
  BufferPool& operator=(const BufferPool&) = delete;
  // Every handle must be gone by now (stages stopped, queues emptied).
  ~BufferPool() { assert(in_use() == 0); }

  Handle try_acquire() noexcept {
    const std::size_t start = next_.fetch_add(1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < count_; ++i) {
      Slot& s = slots_[(start + i) % count_];
      std::int32_t expected = 0;
      if (s.refs.load(std::memory_order_relaxed) == 0 &&
          s.refs.compare_exchange_strong(expected, 1, std::memory_order_acquire, std::memory_order_relaxed)) {
        return Handle(&s);
      }
    }
    return Handle();
  }

  std::size_t size() const noexcept { return count_; }
  std::size_t in_use() const noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < count_; ++i) n += slots_[i].refs.load(std::memory_order_acquire) != 0;
    return n;
  }

 private:
  std::unique_ptr<Slot[]> slots_;
  std::size_t count_;
  alignas(kCacheLineBytes) std::atomic<std::size_t> next_{0};
};

}  // namespace arfluid
