// LatencyHistogram: buckets cover every value, percentiles land within the
// bucket resolution, and snapshots subtract into interval percentiles.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/latency_histogram.hpp"

namespace arfluid {
namespace {

TEST(LatencyHistogram, BucketsContainTheirValues) {
  for (std::int64_t v : {0LL, 1LL, 15LL, 16LL, 17LL, 100LL, 1000LL, 123456LL, 99999999LL, 1LL << 40}) {
    const int b = LatencyHistogram::bucket_of(static_cast<std::uint64_t>(v));
    EXPECT_LE(LatencyHistogram::bucket_low(b), v);
    EXPECT_GT(LatencyHistogram::bucket_low(b + 1), v);
  }
}

TEST(LatencyHistogram, PercentilesWithinResolution) {
  LatencyHistogram h;
  for (int i = 1; i <= 10000; ++i) h.record(i * 1000);  // 1 us .. 10 ms
  const auto s = h.snapshot();
  EXPECT_EQ(s.total, 10000u);
  EXPECT_NEAR(static_cast<double>(s.quantile(0.5)), 5.0e6, 5.0e6 / 32);
  EXPECT_NEAR(static_cast<double>(s.quantile(0.99)), 9.9e6, 9.9e6 / 32);
  EXPECT_EQ(LatencyHistogram::Snapshot{}.quantile(0.5), 0);
}

TEST(LatencyHistogram, SnapshotsSubtract) {
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.record(1000);
  const auto a = h.snapshot();
  for (int i = 0; i < 100; ++i) h.record(1'000'000);
  const auto d = h.snapshot() - a;
  EXPECT_EQ(d.total, 100u);
  EXPECT_NEAR(static_cast<double>(d.quantile(0.5)), 1e6, 1e6 / 32);
}

}  // namespace
}  // namespace arfluid
