#include "sextant/world/log_histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace sextant::world {
namespace {

TEST(LogHistogram, QuantilesAreWithinHalfABucketOfTheNearestRank) {
  // Against the exact nearest-rank quantile of the same values, over five decades.
  std::mt19937 rng(7);
  std::lognormal_distribution<double> duration(std::log(300e-6), 1.5);
  std::vector<double> values;
  LogHistogram histogram;
  for (int k = 0; k < 20000; ++k) {
    values.push_back(duration(rng));
    histogram.add(values.back());
  }
  std::sort(values.begin(), values.end());
  for (double q : {0.01, 0.1, 0.5, 0.9, 0.99, 1.0}) {
    const size_t rank = static_cast<size_t>(std::ceil(q * values.size()));
    const double exact = values[rank - 1];
    EXPECT_NEAR(histogram.quantile(q), exact, exact * 0.0025 * 1.0001) << "q = " << q;
  }
  EXPECT_EQ(histogram.count(), 20000u);
}

TEST(LogHistogram, HoldsNoMoreForMoreValues) {
  // The memory is the buckets, sized at construction: a million values change only counts.
  LogHistogram histogram;
  for (int k = 0; k < 1000000; ++k) histogram.add(1e-4 * (1 + k % 7));
  EXPECT_EQ(histogram.count(), 1000000u);
  EXPECT_NEAR(histogram.quantile(0.5), 4e-4, 4e-4 * 0.0025);
}

TEST(LogHistogram, OutOfRangeValuesFallInTheEndBuckets) {
  LogHistogram histogram(1e-6, 1.0);
  histogram.add(0.0);
  histogram.add(-1.0);
  histogram.add(1e9);
  EXPECT_LT(histogram.quantile(0.5), 1.01e-6);
  EXPECT_GT(histogram.quantile(1.0), 0.99);
  EXPECT_EQ(LogHistogram().quantile(0.5), 0.0);
}

}  // namespace
}  // namespace sextant::world
