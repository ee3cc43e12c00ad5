// Tracer's recording buffers and its Chrome Trace Event JSON exporter.
//
// Format reference: the Trace Event Format document (complete events "X",
// metadata "M" thread_name, instant events "i", flow events "s"/"t"/"f").
// Flow points are placed at the middle of the slice they belong to and "t"/"f"
// carry "bp":"e", so every viewer binds each to that enclosing slice.
#include "runtime/trace.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>

#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid {

namespace {

std::size_t round_up_pow2(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

void append_json_string(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

// Microseconds with nanosecond resolution, as the format wants.
void append_us(std::string& out, std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld.%03lld", static_cast<long long>(ns / 1000),
                static_cast<long long>(ns % 1000));
  out += buf;
}

struct TaggedEvent {
  TraceEvent e;
  int tid;
};

}  // namespace

TraceBuffer::TraceBuffer(std::string thread_name, int tid, std::size_t capacity)
    : name_(std::move(thread_name)), tid_(tid), slots_(round_up_pow2(std::max<std::size_t>(capacity, 2))),
      mask_(slots_.size() - 1) {}

void TraceBuffer::snapshot(std::vector<TraceEvent>& out) const {
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  const std::uint64_t first = head > slots_.size() ? head - slots_.size() : 0;
  for (std::uint64_t i = first; i < head; ++i) {
    const Slot& s = slots_[i & mask_];
    const std::uint64_t seq = s.seq.load(std::memory_order_acquire);
    if (seq != 2 * i + 2) continue;  // overwritten since we read head
    TraceEvent e;
    e.name = s.name.load(std::memory_order_acquire);
    e.frame_id = s.frame_id.load(std::memory_order_acquire);
    e.begin_ns = s.begin_ns.load(std::memory_order_acquire);
    e.end_ns = s.end_ns.load(std::memory_order_acquire);
    e.kind = static_cast<TraceEvent::Kind>(s.kind.load(std::memory_order_acquire));
    if (s.seq.load(std::memory_order_relaxed) != seq) continue;  // torn: written while we copied
    out.push_back(e);
  }
}

TraceBuffer* Tracer::add_thread(const std::string& thread_name, std::size_t capacity) {
  std::lock_guard lock(mutex_);
  buffers_.push_back(std::make_unique<TraceBuffer>(thread_name, static_cast<int>(buffers_.size()) + 1, capacity));
  return buffers_.back().get();
}

std::uint64_t Tracer::overwritten() const {
  std::lock_guard lock(mutex_);
  std::uint64_t n = 0;
  for (const auto& b : buffers_) n += b->overwritten();
  return n;
}

std::string Tracer::chrome_json() const {
  std::vector<TaggedEvent> events;
  std::vector<std::pair<int, std::string>> threads;
  {
    std::lock_guard lock(mutex_);
    std::vector<TraceEvent> one;
    for (const auto& b : buffers_) {
      one.clear();
      b->snapshot(one);
      for (const TraceEvent& e : one) events.push_back({e, b->tid()});
      threads.emplace_back(b->tid(), b->thread_name());
    }
  }
  const int pid = static_cast<int>(::getpid());
  const std::string pid_tid_prefix = ",\"pid\":" + std::to_string(pid) + ",\"tid\":";

  std::string out;
  out.reserve(256 + events.size() * 160);
  out += "{\"displayTimeUnit\":\"ns\",\"traceEvents\":[\n";
  bool first = true;
  auto begin_event = [&] {
    if (!first) out += ",\n";
    first = false;
  };

  begin_event();
  out += "{\"ph\":\"M\",\"name\":\"process_name\"" + pid_tid_prefix + "0,\"args\":{\"name\":\"arfluid\"}}";
  for (const auto& [tid, name] : threads) {
    begin_event();
    out += "{\"ph\":\"M\",\"name\":\"thread_name\"" + pid_tid_prefix + std::to_string(tid) + ",\"args\":{\"name\":";
    append_json_string(out, name);
    out += "}}";
  }

  for (const TaggedEvent& t : events) {
    const TraceEvent& e = t.e;
    begin_event();
    out += "{\"name\":";
    append_json_string(out, e.name);
    if (e.kind == TraceEvent::Kind::kSlice) {
      out += ",\"cat\":\"stage\",\"ph\":\"X\",\"ts\":";
      append_us(out, e.begin_ns);
      out += ",\"dur\":";
      append_us(out, std::max<std::int64_t>(e.end_ns - e.begin_ns, 0));
    } else {
      out += ",\"cat\":\"timing\",\"ph\":\"i\",\"s\":\"t\",\"ts\":";
      append_us(out, e.begin_ns);
    }
    out += pid_tid_prefix + std::to_string(t.tid) + ",\"args\":{\"frame_id\":" + std::to_string(e.frame_id) + "}}";
  }

  // One flow per frame through its slices in time order.
  std::map<FrameId, std::vector<const TaggedEvent*>> by_frame;
  for (const TaggedEvent& t : events) {
    if (t.e.kind == TraceEvent::Kind::kSlice && t.e.frame_id != kNoFrame) by_frame[t.e.frame_id].push_back(&t);
  }
  for (auto& [frame, slices] : by_frame) {
    if (slices.size() < 2) continue;
    std::stable_sort(slices.begin(), slices.end(),
                     [](const TaggedEvent* a, const TaggedEvent* b) { return a->e.begin_ns < b->e.begin_ns; });
    for (std::size_t i = 0; i < slices.size(); ++i) {
      const TraceEvent& e = slices[i]->e;
      const char* ph = i == 0 ? "s" : (i + 1 == slices.size() ? "f" : "t");
      begin_event();
      out += "{\"name\":\"frame\",\"cat\":\"frame\",\"ph\":\"";
      out += ph;
      out += "\",\"id\":" + std::to_string(frame) + ",\"ts\":";
      append_us(out, e.begin_ns + std::max<std::int64_t>(e.end_ns - e.begin_ns, 0) / 2);
      if (i != 0) out += ",\"bp\":\"e\"";
      out += pid_tid_prefix + std::to_string(slices[i]->tid) + "}";
    }
  }
  out += "\n]}\n";
  return out;
}

void Tracer::write_chrome_json(const std::string& path) const {
  write_file_atomically(path, chrome_json(), "the trace");
}

}  // namespace arfluid
