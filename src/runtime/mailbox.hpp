// Mailbox: a lock-free "newest wins" hand-off (triple buffer), one writer, one reader.
//
// Three slots, each owned at any instant by exactly one of: the writer (its
// back slot), the reader (its front slot), or neither (the middle slot, the
// newest published value). Publishing swaps back and middle; reading swaps
// middle and front when the middle holds something new. A slot is never read
// and written at once, so a value never tears, and neither side ever waits.
// The three values are constructed up front and reused: writing in place
// through `back()` allocates nothing (a mesh's vectors keep their capacity).
// Each published value carries a sequence number (1, 2, ...) so the reader can
// tell new from already seen; a value replaced before the reader took it is
// counted as overwritten.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "runtime/cache_line.hpp"
#include "runtime/doorbell.hpp"
#include "runtime/single_writer.hpp"

namespace arfluid {

template <typename T>
class Mailbox {
 public:
  Mailbox() = default;
  explicit Mailbox(const T& initial) : slots_{Slot{initial, 0}, Slot{initial, 0}, Slot{initial, 0}} {}
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  // ---- writer side (one thread) ----
  // The slot to fill in place; it holds whatever was there three publishes ago.
  T& back() noexcept { return slots_[writer_.back].value; }

  // Makes the back slot the newest value. Returns its sequence number.
  std::uint64_t publish() noexcept {
    const std::uint64_t seq = ++writer_.seq;
    slots_[writer_.back].seq = seq;
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(writer_.back | kFresh), std::memory_order_acq_rel);
    if (old & kFresh) add_single_writer(writer_.overwritten, std::uint64_t{1});
    writer_.back = old & kIndexMask;
    writer_.published.store(seq, std::memory_order_relaxed);
    if (doorbell_ != nullptr) doorbell_->ring();
    return seq;
  }

  std::uint64_t publish(const T& v) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    back() = v;
    return publish();
  }
  std::uint64_t publish(T&& v) noexcept(std::is_nothrow_move_assignable_v<T>) {
    back() = std::move(v);
    return publish();
  }

  // ---- reader side (one thread) ----
  // Takes the newest value if one was published since the last call; true if so.
  bool update() noexcept {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    const std::uint8_t old = middle_.exchange(reader_.front, std::memory_order_acq_rel);
    reader_.front = old & kIndexMask;
    return true;
  }
  // The reader's current value and its sequence number (0: nothing published yet).
  const T& front() const noexcept { return slots_[reader_.front].value; }
  std::uint64_t front_seq() const noexcept { return slots_[reader_.front].seq; }

  // Copies the newest value into `out` if it is new; true if so.
  bool try_read(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    if (!update()) return false;
    out = front();
    return true;
  }

  // Rung on every publish, so a reader stage can sleep until there is news.
  void connect(Doorbell* reader) noexcept { doorbell_ = reader; }

  // ---- any thread ----
  std::uint64_t published() const noexcept { return writer_.published.load(std::memory_order_relaxed); }
  std::uint64_t overwritten() const noexcept { return writer_.overwritten.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;

  struct Slot {
    T value{};
    std::uint64_t seq = 0;
  };

  // Each side's private state on its own line; the shared middle on a third.
  struct alignas(kCacheLineBytes) Writer {
    std::uint8_t back = 0;
    std::uint64_t seq = 0;
    std::atomic<std::uint64_t> published{0};
    std::atomic<std::uint64_t> overwritten{0};
  };
  struct alignas(kCacheLineBytes) Reader {
    std::uint8_t front = 2;
  };
  static_assert(sizeof(Writer) == kCacheLineBytes && sizeof(Reader) == kCacheLineBytes);

  std::array<Slot, 3> slots_{};
  Writer writer_;
  Reader reader_;
  alignas(kCacheLineBytes) std::atomic<std::uint8_t> middle_{1};
  Doorbell* doorbell_ = nullptr;
};

}  // namespace arfluid
