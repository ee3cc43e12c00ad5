// Counters that one thread writes and others read.
//
// With a single writer an increment needs no locked read-modify-write: a
// relaxed load and store of the writer's own value is enough, and readers see
// some recent value. Stage counters, the Doorbell's wait counts and the
// Mailbox's overwrite count are such counters.
#pragma once

#include <atomic>

namespace arfluid {

template <typename U>
inline void add_single_writer(std::atomic<U>& counter, U n) noexcept {
  counter.store(counter.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
}

}  // namespace arfluid
