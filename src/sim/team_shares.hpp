// Which particles each thread of the team works on: one contiguous range per
// thread, the same for every pass of a substep and between list builds.
//
// Why not `schedule(dynamic)`: a pass writes per-particle results (positions,
// close lists, pair weights) that the next pass reads for the same particles;
// with fixed ranges they stay in the cache of the core that wrote them instead
// of moving between the cores at every pass (at 1k particles that traffic cost
// more than the arithmetic). The ranges are balanced by the work a particle
// costs (its Verlet-list length), and they only decide who computes a
// particle, never what: results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/thread_totals.hpp"

namespace arfluid::sim {

struct ParticleRange {
  int begin = 0, end = 0;
};

class TeamShares {
 public:
  // One thread (e.g. in `omp single`): split [0, n) into `team` ranges of about
  // equal Σ (fixed_cost + count[i]).
  void balance(const std::vector<uint16_t>& count, int n, int team, int fixed_cost) {
    start_.assign(static_cast<size_t>(team) + 1, n);
    start_[0] = 0;
    int64_t total = 0;
    for (int i = 0; i < n; ++i) total += fixed_cost + count[i];
    int64_t sum = 0;
    int t = 1;
    for (int i = 0; i < n && t < team; ++i) {
      sum += fixed_cost + count[i];
      while (t < team && sum * team >= total * t) start_[static_cast<size_t>(t++)] = i + 1;
    }
  }
  int team() const { return static_cast<int>(start_.size()) - 1; }
  // The calling thread's range (balance() must have been called for this team size).
  ParticleRange mine() const {
    const size_t t = static_cast<size_t>(thread_index());
    return {start_[t], start_[t + 1]};
  }

 private:
  std::vector<int> start_;
};

}  // namespace arfluid::sim
