// What a pass reduces over its particles (the drift since the list build, the
// contact counts, the top speed), kept per thread inside one parallel region.
//
// A pass accumulates into locals, stores them in its thread's own cache line
// and, after a barrier, every thread (or the serial code after the region)
// combines all lines in thread order. Maxima, minima and integer sums do not
// depend on that order, so the totals are the same for any thread count; and
// each line is written once per pass, so no line needs resetting.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "runtime/cache_line.hpp"

namespace arfluid::sim {

struct alignas(kCacheLineBytes) PassTotals {
  float drift2 = 0;  // max |x − x_build|² (m²)
  float moved2 = 0;  // max |x − x_pred|² at the end of a substep (m²)
  float speed2 = 0;  // max |v|² (m²/s²)
  uint64_t contacts = 0;
  uint64_t penetrations = 0;
  uint32_t first_bad_id = std::numeric_limits<uint32_t>::max();

  void merge(const PassTotals& o) {
    drift2 = std::max(drift2, o.drift2);
    moved2 = std::max(moved2, o.moved2);
    speed2 = std::max(speed2, o.speed2);
    contacts += o.contacts;
    penetrations += o.penetrations;
    first_bad_id = std::min(first_bad_id, o.first_bad_id);
  }
};
static_assert(sizeof(PassTotals) == kCacheLineBytes);

inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

class ThreadTotals {
 public:
  // Serial code, before the region: room for as many threads as it may have.
  void reserve() {
#ifdef _OPENMP
    lines_.resize(static_cast<size_t>(omp_get_max_threads()));
#else
    lines_.resize(1);
#endif
  }
  // The calling thread's line (reserve() must have been called).
  void store(const PassTotals& t) {
    const int k = thread_index();
    lines_[static_cast<size_t>(k)] = t;
    if (k == 0) team_ = team_size();
  }
  // After the barrier that follows every thread's store(), or after the region:
  // the total of the team that stored last.
  PassTotals total() const {
    PassTotals sum;
    for (int k = 0; k < team_; ++k) sum.merge(lines_[static_cast<size_t>(k)]);
    return sum;
  }

 private:
  std::vector<PassTotals> lines_;
  int team_ = 1;
};

}  // namespace arfluid::sim
