// Stage's thread loop: work, sleep on the doorbell when idle, stop by policy.
#include "runtime/stage.hpp"

#include <pthread.h>
#include <sys/prctl.h>

#include <algorithm>

namespace arfluid {

bool StageContext::sleep_until(std::int64_t t_ns) noexcept {
  const std::int64_t start = now_ns();
  std::int64_t now = start;
  while (now < t_ns && !stopping()) {
    doorbell_.wait_for(t_ns - now);
    now = now_ns();
  }
  slept_ns_ += now - start;
  return !stopping();
}

Stage::Stage(Options options, Body body, Discard discard)
    : options_(std::move(options)), body_(std::move(body)), discard_(std::move(discard)), ctx_(options_.name, options_.doorbell_spin_ns, options_.follow_cadence),
      stop_policy_(options_.on_stop) {}

Stage::~Stage() { stop(); }

void Stage::start() {
  if (thread_.joinable()) return;
  ctx_.stop_requested_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void Stage::stop() { stop(options_.on_stop); }

void Stage::stop(StopPolicy policy) {
  if (!thread_.joinable()) return;
  stop_policy_ = policy;  // read by the thread after it sees stop_requested_
  ctx_.stop_requested_.store(true, std::memory_order_release);
  ctx_.doorbell_.ring();
  thread_.join();
}

StageCounters Stage::counters() const noexcept {
  const auto& h = ctx_.hot_;
  return StageCounters{h.in.load(std::memory_order_relaxed), h.out.load(std::memory_order_relaxed),
                       h.dropped.load(std::memory_order_relaxed), h.busy_ns.load(std::memory_order_relaxed),
                       h.wakeups.load(std::memory_order_relaxed)};
}

void Stage::rethrow_if_failed() const {
  if (failed() && error_) std::rethrow_exception(error_);
}

bool Stage::run_body() {
  ctx_.slept_ns_ = 0;
  const std::int64_t begin = now_ns();
  const bool worked = body_(ctx_);
  if (worked) add_single_writer(ctx_.hot_.busy_ns, std::max<std::int64_t>(now_ns() - begin - ctx_.slept_ns_, 0));
  return worked;
}

void Stage::run() noexcept {
  // Linux limits thread names to 15 characters.
  pthread_setname_np(pthread_self(), options_.name.substr(0, 15).c_str());
  // Timed sleeps (sleep_until, the Doorbell's cadence window) end when asked,
  // not up to the default 50 µs later that the kernel may batch them by.
  prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
  try {
    while (!ctx_.stopping()) {
      if (!run_body() && !ctx_.stopping()) {
        ctx_.doorbell_.wait_for(options_.idle_timeout_ns);
        add_single_writer(ctx_.hot_.wakeups, std::uint64_t{1});
      }
    }
    if (stop_policy_ == StopPolicy::kDrain) {
      const std::int64_t deadline = now_ns() + options_.drain_timeout_ns;
      while (now_ns() < deadline && run_body()) {
      }
    }
    if (discard_) ctx_.count_dropped(discard_());
  } catch (...) {
    error_ = std::current_exception();
    failed_.store(true, std::memory_order_release);
  }
}

}  // namespace arfluid
