// The hand-off latency and chain throughput measurements (see handoff.hpp).
#include "runtime/bench/handoff.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "runtime/bounded_fifo.hpp"
#include "runtime/machine.hpp"
#include "runtime/mailbox.hpp"
#include "runtime/pipeline.hpp"
#include "runtime/stage.hpp"

namespace arfluid::bench {

namespace {

struct Sample {
  std::int64_t sent_ns = 0;
  std::uint64_t seq = 0;
};

// The baseline: a queue that takes a lock on every push and pop.
class MutexQueue {
 public:
  void push(const Sample& s) {
    {
      std::lock_guard lock(mutex_);
      items_.push_back(s);
    }
    if (doorbell_ != nullptr) doorbell_->ring();
    else cv_.notify_one();
  }
  bool try_pop(Sample& out) {
    std::lock_guard lock(mutex_);
    if (items_.empty()) return false;
    out = items_.front();
    items_.pop_front();
    return true;
  }
  // Condition-variable wait, for the classic variant.
  bool wait_pop(Sample& out, const std::atomic<bool>& stop) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return !items_.empty() || stop.load(); });
    if (items_.empty()) return false;
    out = items_.front();
    items_.pop_front();
    return true;
  }
  void wake_all() {
    std::lock_guard lock(mutex_);
    cv_.notify_all();
  }
  void connect(Doorbell* d) { doorbell_ = d; }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Sample> items_;
  Doorbell* doorbell_ = nullptr;
};

// The floor under every sleeping consumer: no queue, one slot and a futex
// word. The consumer sleeps in the kernel until the word changes (no spin);
// what is left is the kernel's and the host's wake-up. Valid only for one
// hand-off at a time, as these are (the slot is not a queue).
class FutexWord {
 public:
  void push(const Sample& s) {
    slot_ = s;
    seq_.fetch_add(1, std::memory_order_release);
    futex(FUTEX_WAKE_PRIVATE, 1, nullptr);
  }
  bool wait_pop(Sample& out, const std::atomic<bool>& stop) {
    for (;;) {
      const std::uint32_t seq = seq_.load(std::memory_order_acquire);
      if (seq != taken_) {
        taken_ = seq;
        out = slot_;
        return true;
      }
      if (stop.load(std::memory_order_acquire)) return false;
      const timespec timeout{0, 50'000'000};  // so a stop is seen without a wake
      futex(FUTEX_WAIT_PRIVATE, seq, &timeout);  // returns at once if seq_ moved on
    }
  }

 private:
  long futex(int op, std::uint32_t value, const timespec* timeout) {
    return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&seq_), op, value, timeout, nullptr, 0);
  }
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  Sample slot_;
  std::atomic<std::uint32_t> seq_{0};
  std::uint32_t taken_ = 0;  // consumer only
};

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

LatencyStats summarize(std::vector<std::int64_t>& lat_ns) {
  LatencyStats s;
  s.samples = lat_ns.size();
  if (lat_ns.empty()) return s;
  std::sort(lat_ns.begin(), lat_ns.end());
  auto at = [&](double q) { return 1e-3 * static_cast<double>(lat_ns[static_cast<std::size_t>(q * static_cast<double>(lat_ns.size() - 1))]); };
  s.p50_us = at(0.50);
  s.p99_us = at(0.99);
  s.max_us = 1e-3 * static_cast<double>(lat_ns.back());
  double sum = 0;
  for (auto v : lat_ns) sum += static_cast<double>(v);
  s.mean_us = 1e-3 * sum / static_cast<double>(lat_ns.size());
  return s;
}

}  // namespace

const char* to_string(Handoff h) {
  switch (h) {
    case Handoff::kFifo: return "fifo";
    case Handoff::kMailbox: return "mailbox";
    case Handoff::kMutexDeque: return "mutex_deque";
    case Handoff::kMutexCondvar: return "mutex_deque_condvar";
    case Handoff::kFutexWord: return "futex_word";
  }
  return "unknown";
}

const char* to_string(Pacing p) {
  switch (p) {
    case Pacing::kPaced: return "paced";
    case Pacing::kBurst: return "burst";
    case Pacing::kPeriodic: return "periodic";
  }
  return "unknown";
}

HandoffOptions options_for(Pacing p, int samples) {
  HandoffOptions o;
  o.samples = samples;
  switch (p) {
    case Pacing::kPaced:
      o.gap_min_ns = 500'000;
      o.gap_max_ns = 2'000'000;
      break;
    case Pacing::kBurst:
      o.gap_min_ns = 2'000;
      o.gap_max_ns = 40'000;
      break;
    case Pacing::kPeriodic: o.period_ns = 1'000'000; break;
  }
  return o;
}

LatencyStats measure_handoff(Handoff kind, const HandoffOptions& o) {
  const std::int64_t spin_ns = o.spin_ns < 0 ? Doorbell::kDefaultSpinNs : o.spin_ns;
  BoundedFifo<Sample> fifo(64, OnFull::kDropNewest);
  Mailbox<Sample> mailbox;
  MutexQueue mutex_queue;
  FutexWord futex_word;
  std::vector<std::int64_t> lat;
  // Touch every page of the sample buffer now: a first touch during the run is
  // a page fault in the consumer's hand-off path (measured on these virtual
  // machines: 14 µs median, 47–119 µs at p99) and would be counted as hand-off
  // latency (every 512th sample).
  lat.resize(static_cast<std::size_t>(o.samples));
  lat.clear();
  std::atomic<std::uint64_t> received{0};
  std::atomic<bool> stop_condvar{false};

  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::int64_t> gap(o.gap_min_ns, o.gap_max_ns);
  std::uint64_t sent = 0;
  std::int64_t grid_start_ns = 0, grid_points = 0;
  std::unique_ptr<BoundedFifo<Sample>::Producer> token;

  // The first kWarmupHandoffs of a run are not counted: first touches, and
  // the Doorbell learning a periodic producer's cadence (8 intervals).
  const std::uint64_t total = static_cast<std::uint64_t>(o.samples) + kWarmupHandoffs;
  std::uint64_t woken_in_warmup = 0;
  std::int64_t counted_from_ns = 0, counted_to_ns = 0, cpu_from_ns = 0, cpu_to_ns = 0;
  auto record = [&](const Sample& s, const Doorbell& consumer_bell) {
    if (s.seq <= kWarmupHandoffs) {
      if (s.seq == kWarmupHandoffs) {
        woken_in_warmup = consumer_bell.waits().woken;
        counted_from_ns = now_ns();
        cpu_from_ns = thread_cpu_ns();
      }
    } else {
      lat.push_back(now_ns() - s.sent_ns);
      if (s.seq == total) {
        counted_to_ns = now_ns();
        cpu_to_ns = thread_cpu_ns();
      }
    }
    received.store(received.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  };

  Stage::Options consumer_options{"bench-consumer", StopPolicy::kDiscard};
  consumer_options.doorbell_spin_ns = spin_ns;
  consumer_options.follow_cadence = o.follow_cadence;
  Stage consumer(consumer_options, [&](StageContext& ctx) {
    Sample s;
    switch (kind) {
      case Handoff::kFifo:
        if (!fifo.try_pop(s)) return false;
        break;
      case Handoff::kMailbox:
        if (!mailbox.update()) return false;
        s = mailbox.front();
        break;
      case Handoff::kMutexDeque:
        if (!mutex_queue.try_pop(s)) return false;
        break;
      case Handoff::kMutexCondvar:
        if (!mutex_queue.wait_pop(s, stop_condvar)) return false;
        break;
      case Handoff::kFutexWord:
        if (!futex_word.wait_pop(s, stop_condvar)) return false;
        break;
    }
    record(s, ctx.doorbell());
    return true;
  });
  if (kind == Handoff::kFifo) fifo.connect(&consumer.doorbell());
  if (kind == Handoff::kMailbox) mailbox.connect(&consumer.doorbell());
  if (kind == Handoff::kMutexDeque) mutex_queue.connect(&consumer.doorbell());

  Stage producer({"bench-producer"}, [&](StageContext& ctx) {
    if (ctx.stopping() || sent >= total) return false;
    if (o.period_ns > 0) {
      // A camera keeps its clock: one hand-off at a time, so an item due while
      // the last is still on its way is skipped (a dropped frame), never sent
      // late; a late send would also move the rhythm the consumer learns.
      if (grid_start_ns == 0) grid_start_ns = now_ns();
      if (!ctx.sleep_until(grid_start_ns + ++grid_points * o.period_ns)) return false;
      if (received.load(std::memory_order_acquire) < sent) return true;
    } else {
      // One hand-off at a time: wait until the previous one arrived, then idle.
      while (received.load(std::memory_order_acquire) < sent) {
        if (ctx.stopping()) return false;
        std::this_thread::yield();
      }
      if (!ctx.sleep_until(now_ns() + gap(rng))) return false;
    }
    const Sample s{now_ns(), ++sent};
    switch (kind) {
      case Handoff::kFifo:
        if (!token) token = std::make_unique<BoundedFifo<Sample>::Producer>(fifo);
        fifo.try_push(*token, Sample{s});
        break;
      case Handoff::kMailbox: mailbox.publish(s); break;
      case Handoff::kMutexDeque:
      case Handoff::kMutexCondvar: mutex_queue.push(s); break;
      case Handoff::kFutexWord: futex_word.push(s); break;
    }
    return true;
  });

  Pipeline p;
  p.add(producer);
  p.add(consumer);
  p.start();
  while (received.load(std::memory_order_acquire) < total) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a third thread: wake it seldom
  }
  // Every sample's wake came before its record; read before stop() rings once more.
  const DoorbellWaits waits = consumer.doorbell().waits();
  producer.stop();
  stop_condvar = true;
  mutex_queue.wake_all();
  consumer.stop();
  LatencyStats stats = summarize(lat);
  if (counted_to_ns > counted_from_ns) {
    stats.consumer_cpu_pct = 100.0 * static_cast<double>(cpu_to_ns - cpu_from_ns) / static_cast<double>(counted_to_ns - counted_from_ns);
  }
  if (kind != Handoff::kMutexCondvar && kind != Handoff::kFutexWord) {
    stats.woken_pct = 100.0 * static_cast<double>(waits.woken - woken_in_warmup) / static_cast<double>(o.samples);
  }
  return stats;
}

ThroughputStats measure_chain(std::uint64_t items, std::size_t capacity, std::int64_t spin_ns) {
  auto options = [&](const char* name) {
    Stage::Options o{name};
    o.doorbell_spin_ns = spin_ns < 0 ? Doorbell::kDefaultSpinNs : spin_ns;
    return o;
  };
  using Q = BoundedFifo<std::uint64_t>;
  Q q1(capacity, OnFull::kDropNewest), q2(capacity, OnFull::kDropNewest), q3(capacity, OnFull::kDropNewest);
  std::unique_ptr<Q::Producer> t1;
  std::uint64_t next = 0;
  std::atomic<std::uint64_t> delivered{0};

  // Relays take what is queued in one bulk pop and pass it on item by item;
  // a full downstream queue is back-pressure here, not a drop: yield, retry.
  struct Relay {
    std::array<std::uint64_t, 64> batch{};
    std::size_t n = 0, next = 0;
    std::unique_ptr<Q::Consumer> in;
    std::unique_ptr<Q::Producer> out;
  };
  auto relay = [](Q& in, Q& out, Relay& r) {
    if (!r.out) {
      r.in = std::make_unique<Q::Consumer>(in);
      r.out = std::make_unique<Q::Producer>(out);
    }
    if (r.next == r.n) {
      r.n = in.try_pop_bulk(*r.in, r.batch.data(), r.batch.size());
      r.next = 0;
      if (r.n == 0) return false;
    }
    while (r.next < r.n) {
      if (!out.try_push(*r.out, std::uint64_t{r.batch[r.next]})) {
        std::this_thread::yield();
        return true;
      }
      ++r.next;
    }
    return true;
  };
  Relay ra, rb;
  std::unique_ptr<Q::Consumer> sink_token;

  Stage source(options("chain-source"), [&](StageContext& ctx) {
    if (ctx.stopping() || next >= items) return false;
    if (!t1) t1 = std::make_unique<Q::Producer>(q1);
    if (q1.try_push(*t1, std::uint64_t{next})) ++next;
    else std::this_thread::yield();
    return true;
  });
  Stage a(options("chain-relay-a"), [&](StageContext&) { return relay(q1, q2, ra); });
  Stage b(options("chain-relay-b"), [&](StageContext&) { return relay(q2, q3, rb); });
  Stage sink(options("chain-sink"), [&](StageContext&) {
    if (!sink_token) sink_token = std::make_unique<Q::Consumer>(q3);
    std::array<std::uint64_t, 64> batch;
    const std::size_t n = q3.try_pop_bulk(*sink_token, batch.data(), batch.size());
    if (n == 0) return false;
    delivered.store(delivered.load(std::memory_order_relaxed) + n, std::memory_order_release);
    return true;
  });
  q1.connect(&a.doorbell());
  q2.connect(&b.doorbell());
  q3.connect(&sink.doorbell());

  Pipeline p;
  p.add(source);
  p.add(a);
  p.add(b);
  p.add(sink);
  const std::int64_t t0 = now_ns();
  p.start();
  while (delivered.load(std::memory_order_acquire) < items) std::this_thread::sleep_for(std::chrono::microseconds(200));
  const std::int64_t t1_ns = now_ns();
  p.stop();
  ThroughputStats s;
  s.items = delivered.load();
  s.seconds = ns_to_s(t1_ns - t0);
  s.items_per_s = static_cast<double>(s.items) / s.seconds;
  for (Stage* st : p.stages()) s.sleeps += st->counters().wakeups;
  return s;
}

std::string machine_description() {
  return std::to_string(std::thread::hardware_concurrency()) + " cores, " + cpu_model();
}

}  // namespace arfluid::bench
