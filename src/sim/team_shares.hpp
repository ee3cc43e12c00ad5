// Which particles each thread of the team works on: one contiguous range per
// thread, the same for every pass of a substep.
//
// Why not `schedule(dynamic)`: a pass writes per-particle results (positions,
// close lists, pair weights) that the next pass reads for the same particles;
// with fixed ranges they stay in the cache of the core that wrote them instead
// of moving between the cores at every pass (at 1k particles that traffic cost
// more than the arithmetic). The ranges split the particles' work (list length
// plus a fixed cost) in proportion to each thread's measured speed: the passes
// report how long each thread was busy, and after every substep the split
// moves towards equal busy times (a core shared with another process, or
// slowed by the host, gets less). The ranges only decide who computes a
// particle, never what: results do not depend on them or on the thread count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "runtime/cache_line.hpp"
#include "runtime/time.hpp"
#include "sim/thread_totals.hpp"

namespace arfluid::sim {

struct ParticleRange {
  int begin = 0, end = 0;
};

class TeamShares {
 public:
  // One thread (e.g. in `omp single`): the work of each particle is
  // fixed_cost + count[i]; ranges for a team of `team` threads.
  void balance(const std::vector<uint16_t>& count, int n, int team, int fixed_cost) {
    prefix_.resize(static_cast<size_t>(n) + 1);
    prefix_[0] = 0;
    for (int i = 0; i < n; ++i) prefix_[static_cast<size_t>(i) + 1] = prefix_[static_cast<size_t>(i)] + fixed_cost + count[i];
    if (static_cast<int>(speed_.size()) != team) speed_.assign(static_cast<size_t>(team), 1.0);
    busy_.assign(static_cast<size_t>(team), Busy{});
    split();
  }

  int team() const { return static_cast<int>(start_.size()) - 1; }

  // The calling thread's range (balance() must have been called for this team size).
  ParticleRange mine() const {
    const size_t t = static_cast<size_t>(thread_index());
    return {start_[t], start_[t + 1]};
  }

  // The calling thread was busy `ns` (now_ns() differences) on its range in a pass.
  void add_busy(int64_t ns) { busy_[static_cast<size_t>(thread_index())].ns += ns; }

  // Serial code, after the region: each thread's speed (work per busy second)
  // from the passes since the last call, averaged with the previous estimate,
  // and the ranges split again in proportion.
  void adapt() {
    const size_t team = speed_.size();
    if (team < 2) return;
    measured_.resize(team);
    double total = 0;
    for (size_t t = 0; t < team; ++t) {
      const double work = static_cast<double>(prefix_[static_cast<size_t>(start_[t + 1])] - prefix_[static_cast<size_t>(start_[t])]);
      if (!(work > 0) || busy_[t].ns <= 0) return;  // nothing to learn from: keep the split
      measured_[t] = work / static_cast<double>(busy_[t].ns);
      total += measured_[t];
    }
    for (size_t t = 0; t < team; ++t) {
      // Floored, so that no thread's range empties (and stops being measured)
      // after one pass in which its core was taken away.
      speed_[t] = std::max(kMinSpeed, 0.5 * speed_[t] + 0.5 * static_cast<double>(team) * measured_[t] / total);
      busy_[t].ns = 0;
    }
    split();
  }

 private:
  static constexpr double kMinSpeed = 0.2;  // relative to the team's mean of 1

  struct alignas(kCacheLineBytes) Busy {
    int64_t ns = 0;
  };

  void split() {
    const size_t team = speed_.size();
    const int n = static_cast<int>(prefix_.size()) - 1;
    double total_speed = 0;
    for (double s : speed_) total_speed += s;
    start_.assign(team + 1, n);
    start_[0] = 0;
    double before = 0;
    for (size_t t = 1; t < team; ++t) {
      before += speed_[t - 1];
      const auto target = static_cast<int64_t>(static_cast<double>(prefix_.back()) * before / total_speed);
      const auto at = std::lower_bound(prefix_.begin(), prefix_.end(), target) - prefix_.begin();
      start_[t] = std::clamp(static_cast<int>(at), start_[t - 1], n);
    }
  }

  std::vector<int> start_;
  std::vector<int64_t> prefix_;  // prefix_[i]: work of particles 0..i-1
  std::vector<double> speed_;    // relative speed of each thread, mean 1
  std::vector<Busy> busy_;
  std::vector<double> measured_;  // adapt()'s scratch: work per busy ns of each thread
};

}  // namespace arfluid::sim
