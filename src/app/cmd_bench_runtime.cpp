// `arfluid bench runtime`: the runtime's hand-off latency and throughput.
//
//   arfluid bench runtime [--repetitions R] [--samples N] [--items N]
//
// For each transport (BoundedFifo, Mailbox, std::mutex + std::deque with the
// same Doorbell wake-up, and with a condition variable; and, as the floor
// under any sleeping consumer, a bare futex word with no queue) measures isolated
// hand-offs between two stage threads, paced (consumer asleep when the item
// comes), burst (item comes within the consumer's spin window) and periodic
// (a camera's fixed rhythm, which the consumer learns); then the
// throughput of a four-stage chain of empty stages. Within a rhythm the
// transports take turns (repetition r starts with the r-th), so a minute in
// which the host is noisy falls on all of them alike. Prints medians over the
// repetitions of each run's p50 and p99, the share of hand-offs that had to
// wake a sleeping consumer (they make the tail), the consumer thread's CPU
// time, and the machine it ran on. SIGINT/SIGTERM stop it after the
// measurement in hand: the rhythm in hand gets its rows over the repetitions
// done, the exit is 128 + the signal.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "runtime/bench/handoff.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

namespace {

struct BenchArgs {
  int repetitions = 3;
  int samples = 3000;
  long long items = 2'000'000;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int run_bench(const BenchArgs& a) {
  std::printf("arfluid bench runtime on %s\n", bench::machine_description().c_str());
  const StopPolling polling("arfluid: bench runtime: stopping after the measurement in hand (Ctrl-C again ends at once)\n");
  int measured = 0;
  auto stopped = [&measured] {
    return report_stopped("bench runtime", std::to_string(measured) +
                                               " measurements; a row marked (N runs) is the median of fewer than --repetitions");
  };
  std::printf("hand-off latency, medians of %d runs of %d hand-offs (us):\n", a.repetitions, a.samples);
  std::printf("  %-22s %-8s %9s %9s %9s %8s %6s\n", "transport", "mode", "p50", "p99", "max", "woken %", "cpu %");
  // The rows of every rhythm; in periodic, the two lock-free hand-offs also
  // with the consumer following the producer's cadence (off by default).
  struct Row {
    bench::Handoff handoff;
    bool follow_cadence;
  };
  const std::vector<Row> common = {{bench::Handoff::kFifo, false},       {bench::Handoff::kMailbox, false},
                                   {bench::Handoff::kMutexDeque, false}, {bench::Handoff::kMutexCondvar, false},
                                   {bench::Handoff::kFutexWord, false}};
  for (const bench::Pacing pacing : {bench::Pacing::kPaced, bench::Pacing::kBurst, bench::Pacing::kPeriodic}) {
    std::vector<Row> rows = common;
    if (pacing == bench::Pacing::kPeriodic) {
      rows.push_back({bench::Handoff::kFifo, true});
      rows.push_back({bench::Handoff::kMailbox, true});
    }
    const int count = static_cast<int>(rows.size());
    std::vector<std::vector<double>> p50(count), p99(count), mx(count), woken(count), cpu(count);
    for (int r = 0; r < a.repetitions && !stop_requested(); ++r) {
      for (int k = 0; k < count && !stop_requested(); ++k) {
        const int t = (r + k) % count;
        bench::HandoffOptions o = bench::options_for(pacing, a.samples);
        o.follow_cadence = rows[t].follow_cadence;
        const bench::LatencyStats s = bench::measure_handoff(rows[t].handoff, o);
        p50[t].push_back(s.p50_us);
        p99[t].push_back(s.p99_us);
        mx[t].push_back(s.max_us);
        woken[t].push_back(s.woken_pct);
        cpu[t].push_back(s.consumer_cpu_pct);
        ++measured;
      }
    }
    for (int t = 0; t < count; ++t) {
      if (p50[t].empty()) continue;  // stopped before its first run
      char woken_text[16] = "-";
      if (median(woken[t]) >= 0) std::snprintf(woken_text, sizeof woken_text, "%.2f", median(woken[t]));
      const std::string name = std::string(bench::to_string(rows[t].handoff)) + (rows[t].follow_cadence ? " +cadence" : "");
      std::printf("  %-22s %-8s %9.2f %9.2f %9.1f %8s %6.1f%s\n", name.c_str(), bench::to_string(pacing), median(p50[t]),
                  median(p99[t]), median(mx[t]), woken_text, median(cpu[t]),
                  static_cast<int>(p50[t].size()) < a.repetitions ? (" (" + std::to_string(p50[t].size()) + " runs)").c_str() : "");
    }
    const bool complete = std::all_of(p50.begin(), p50.end(), [&a](const std::vector<double>& v) {
      return static_cast<int>(v.size()) == a.repetitions;
    });
    if (!complete) return stopped();  // no verdict on a rhythm half measured
    // The target: both lock-free hand-offs under 20 µs at p99, and below the
    // classic blocking queue's (mutex + deque + condition variable).
    const double lock_free = std::max(median(p99[0]), median(p99[1]));
    std::printf("  %-8s lock-free p99 %.2f us: %s 20 us, %s the condvar queue's %.2f; futex floor %.2f\n",
                bench::to_string(pacing), lock_free, lock_free < 20 ? "under" : "NOT under",
                lock_free < median(p99[3]) ? "below" : "NOT below", median(p99[3]), median(p99[4]));
    std::fflush(stdout);
  }
  std::vector<double> rates;
  for (int r = 0; r < a.repetitions && !stop_requested(); ++r) {
    ++measured;
    rates.push_back(bench::measure_chain(static_cast<std::uint64_t>(a.items)).items_per_s);
  }
  if (!rates.empty()) {
    std::printf("4-stage chain of empty stages: %.2f M items/s (median of %zu runs of %lld items)\n",
                median(rates) * 1e-6, rates.size(), a.items);
  }
  if (stop_requested()) return stopped();
  return 0;
}

}  // namespace

void register_bench_runtime(CLI::App& bench, CommandFn& run) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = bench.add_subcommand("runtime", "Hand-off latency (FIFO, mailbox, mutex queue) and chain throughput");
  cmd->add_option("--repetitions", args->repetitions, "Runs of each measurement")->capture_default_str()
      ->check(integer_in(1, 1000));
  cmd->add_option("--samples", args->samples, "Hand-offs per latency run")->capture_default_str()
      ->check(integer_in(100, 100'000'000));
  cmd->add_option("--items", args->items, "Items per throughput run")->capture_default_str()
      ->check(integer_in(1000, 10'000'000'000));
  cmd->callback([args, &run] { run = [args] { return run_bench(*args); }; });
}

}  // namespace arfluid::app
