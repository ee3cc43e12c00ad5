// Per-frame tracing: lock-free per-thread recording, Chrome Trace Event export.
//
// Each stage thread owns one TraceBuffer (a pre-allocated ring; it keeps the
// newest events and counts the ones it overwrote) and records slices (begin and
// end of its work on a frame id) and timing points. Recording takes no lock and
// allocates nothing: a slot is written under a per-slot sequence number
// (seqlock), so the exporter may read while threads still record and skips any
// slot caught mid-write. `Tracer` owns the buffers (registration takes a lock,
// once per thread) and writes Chrome Trace Event JSON that chrome://tracing and
// Perfetto open: complete events ("ph":"X", ts/dur in microseconds,
// args.frame_id), thread names as metadata, timing points as instant events,
// and for every frame seen by more than one slice a flow ("ph" s, t..., f with
// id = frame id, bound to the enclosing slices) that follows it across threads.
// Names must be string literals (stored as pointers).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "runtime/cache_line.hpp"
#include "runtime/time.hpp"
#include "runtime/timing_point.hpp"

namespace arfluid {

struct TraceEvent {
  enum class Kind : std::uint8_t { kSlice, kPoint };
  Kind kind = Kind::kSlice;
  const char* name = "";  // slice name, or to_string(point)
  FrameId frame_id = kNoFrame;
  std::int64_t begin_ns = 0;
  std::int64_t end_ns = 0;  // == begin_ns for a point
};

class TraceBuffer {
 public:
  TraceBuffer(std::string thread_name, int tid, std::size_t capacity);
  TraceBuffer(const TraceBuffer&) = delete;
  TraceBuffer& operator=(const TraceBuffer&) = delete;

  // ---- the owning thread only ----
  void slice(const char* name, FrameId frame_id, std::int64_t begin_ns, std::int64_t end_ns) noexcept {
    write(TraceEvent::Kind::kSlice, name, frame_id, begin_ns, end_ns);
  }
  void point(TimingPoint p, FrameId frame_id, std::int64_t t_ns) noexcept {
    write(TraceEvent::Kind::kPoint, to_string(p), frame_id, t_ns, t_ns);
  }

  // ---- any thread ----
  // Appends the events still in the ring, oldest first.
  void snapshot(std::vector<TraceEvent>& out) const;
  const std::string& thread_name() const noexcept { return name_; }
  int tid() const noexcept { return tid_; }
  std::uint64_t recorded() const noexcept { return head_.load(std::memory_order_acquire); }
  std::uint64_t overwritten() const noexcept {
    const std::uint64_t h = recorded();
    return h > slots_.size() ? h - slots_.size() : 0;
  }

 private:
  // All fields atomic (relaxed) so a concurrent snapshot is not a data race;
  // `seq` = 2*index+1 while slot index is being written, 2*index+2 once done.
  struct Slot {
    std::atomic<std::uint64_t> seq{0};
    std::atomic<const char*> name{nullptr};
    std::atomic<std::int64_t> frame_id{0};
    std::atomic<std::int64_t> begin_ns{0};
    std::atomic<std::int64_t> end_ns{0};
    std::atomic<std::uint8_t> kind{0};
  };

  void write(TraceEvent::Kind kind, const char* name, FrameId frame_id, std::int64_t begin_ns,
             std::int64_t end_ns) noexcept {
    const std::uint64_t i = head_.load(std::memory_order_relaxed);
    Slot& s = slots_[i & mask_];
    // Seqlock without fences: fields are stored with release, so a reader
    // that sees any of them also sees the odd sequence number stored before.
    s.seq.store(2 * i + 1, std::memory_order_relaxed);
    s.name.store(name, std::memory_order_release);
    s.frame_id.store(frame_id, std::memory_order_release);
    s.begin_ns.store(begin_ns, std::memory_order_release);
    s.end_ns.store(end_ns, std::memory_order_release);
    s.kind.store(static_cast<std::uint8_t>(kind), std::memory_order_release);
    s.seq.store(2 * i + 2, std::memory_order_release);
    head_.store(i + 1, std::memory_order_release);
  }

  std::string name_;
  int tid_;
  std::vector<Slot> slots_;
  std::uint64_t mask_;
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> head_{0};
};

// Records a slice from construction to destruction; a null buffer records nothing.
class TraceScope {
 public:
  TraceScope(TraceBuffer* buffer, const char* name, FrameId frame_id) noexcept
      : buffer_(buffer), name_(name), frame_id_(frame_id), begin_ns_(buffer ? now_ns() : 0) {}
  TraceScope(const TraceScope&) = delete;
  TraceScope& operator=(const TraceScope&) = delete;
  ~TraceScope() {
    if (buffer_ != nullptr) buffer_->slice(name_, frame_id_, begin_ns_, now_ns());
  }
  // The frame may be known only once the work has begun (a popped item).
  void set_frame(FrameId frame_id) noexcept { frame_id_ = frame_id; }

 private:
  TraceBuffer* buffer_;
  const char* name_;
  FrameId frame_id_;
  std::int64_t begin_ns_;
};

class Tracer {
 public:
  static constexpr std::size_t kDefaultEventsPerThread = std::size_t{1} << 16;

  // A buffer for one recording thread (a power-of-two ring of at least
  // `capacity` events). The Tracer owns it; the pointer stays valid.
  TraceBuffer* add_thread(const std::string& thread_name, std::size_t capacity = kDefaultEventsPerThread);

  // Chrome Trace Event JSON of everything recorded so far.
  std::string chrome_json() const;
  // Writes chrome_json() to `path` through a temporary file and a rename, so a
  // reader never sees half a file and a failed write leaves any old file intact.
  // Throws InputError naming the path on failure.
  void write_chrome_json(const std::string& path) const;

  std::uint64_t overwritten() const;

 private:
  mutable std::mutex mutex_;  // guards the list only; never taken while recording
  std::deque<std::unique_ptr<TraceBuffer>> buffers_;
};

}  // namespace arfluid
