// LatencyHistogram: lock-free log-linear histogram of durations in nanoseconds.
//
// A stage records into it on the hot path (one relaxed add, no allocation) and
// a monitor thread reads percentiles whenever it likes. Buckets are 16 per
// power of two (HdrHistogram's layout with 4 sub-bucket bits), so a reported
// percentile is the middle of its bucket: within 1/32 (3 %) of the true value.
// Snapshots subtract, which gives per-interval percentiles.
#pragma once

#include <array>
#include <atomic>
#include <bit>
#include <cstdint>

namespace arfluid {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kBuckets = (64 - kSubBits + 1) * kSub;

  struct Snapshot {
    std::array<std::uint64_t, kBuckets> counts{};
    std::uint64_t total = 0;

    Snapshot operator-(const Snapshot& earlier) const noexcept {
      Snapshot d;
      for (int i = 0; i < kBuckets; ++i) d.counts[i] = counts[i] - earlier.counts[i];
      d.total = total - earlier.total;
      return d;
    }
    // The q-quantile (0..1) in ns; 0 when empty.
    std::int64_t quantile(double q) const noexcept {
      if (total == 0) return 0;
      const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(total - 1));
      std::uint64_t seen = 0;
      for (int i = 0; i < kBuckets; ++i) {
        seen += counts[i];
        if (seen > rank) return bucket_mid(i);
      }
      return bucket_mid(kBuckets - 1);
    }
  };

  void record(std::int64_t ns) noexcept {
    counts_[bucket_of(ns < 0 ? 0 : static_cast<std::uint64_t>(ns))].fetch_add(1, std::memory_order_relaxed);
  }

  Snapshot snapshot() const noexcept {
    Snapshot s;
    for (int i = 0; i < kBuckets; ++i) {
      s.counts[i] = counts_[i].load(std::memory_order_relaxed);
      s.total += s.counts[i];
    }
    return s;
  }

  static int bucket_of(std::uint64_t v) noexcept {
    if (v < kSub) return static_cast<int>(v);
    const int msb = 63 - std::countl_zero(v);
    const int sub = static_cast<int>((v >> (msb - kSubBits)) & (kSub - 1));
    return (msb - kSubBits + 1) * kSub + sub;
  }
  static std::int64_t bucket_low(int i) noexcept {
    if (i < kSub) return i;
    const int msb = i / kSub + kSubBits - 1;
    return static_cast<std::int64_t>((std::uint64_t{kSub} + static_cast<std::uint64_t>(i % kSub)) << (msb - kSubBits));
  }
  static std::int64_t bucket_mid(int i) noexcept {
    if (i < kSub) return i;
    const int msb = i / kSub + kSubBits - 1;
    return bucket_low(i) + (std::int64_t{1} << (msb - kSubBits)) / 2;
  }

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
};

}  // namespace arfluid
