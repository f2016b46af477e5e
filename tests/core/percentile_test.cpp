// Nearest-rank percentiles against values worked out by hand from the definition
// k = clamp(ceil(q·n), 1, n).
#include "core/percentile.h"

#include <cstdint>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace doppel {
namespace {

std::vector<double> one_to(int n) {
  std::vector<double> v;
  for (int i = 1; i <= n; ++i) v.push_back(i);
  return v;
}

TEST(Percentile, NearestRankOfOneToTwenty) {
  const std::vector<double> v = one_to(20);
  EXPECT_EQ(nearest_rank(0.95, 20), 19);  // 0.95·20 = 19 exactly in doubles
  EXPECT_EQ(percentile(v, 0.95), 19);
  EXPECT_EQ(percentile(v, 0.96), 20);  // ceil(19.2)
  EXPECT_EQ(percentile(v, 0.5), 10);
  EXPECT_EQ(percentile(v, 0.51), 11);  // ceil(10.2)
  EXPECT_EQ(percentile(v, 0.05), 1);
  EXPECT_EQ(percentile(one_to(5), 0.2), 1);
  EXPECT_EQ(percentile(one_to(5), 0.21), 2);
}

TEST(Percentile, EndsAndNoSamples) {
  const std::vector<double> v = one_to(7);
  EXPECT_EQ(nearest_rank(0, 7), 1);  // the smallest, not rank 0
  EXPECT_EQ(percentile(v, 0), 1);
  EXPECT_EQ(nearest_rank(1, 7), 7);
  EXPECT_EQ(percentile(v, 1), 7);
  const std::vector<double> one = {4.5};
  EXPECT_EQ(percentile(one, 0), 4.5);
  EXPECT_EQ(percentile(one, 1), 4.5);
  EXPECT_EQ(nearest_rank(0.5, 0), 0);
  EXPECT_EQ(percentile(std::vector<double>{}, 0.5), 0);
  EXPECT_EQ(percentile(std::vector<std::pair<double, int64_t>>{}, 0.5), 0);
}

// 2 ms five times, 3 ms three times, 10 ms twice: ten samples.
TEST(Percentile, WeightedDistributionCountsEachSample) {
  const std::vector<std::pair<double, int64_t>> d = {{2, 5}, {3, 3}, {10, 2}};
  EXPECT_EQ(percentile(d, 0), 2);
  EXPECT_EQ(percentile(d, 0.5), 2);   // rank 5: the last 2
  EXPECT_EQ(percentile(d, 0.51), 3);  // rank 6
  EXPECT_EQ(percentile(d, 0.8), 3);   // rank 8: the last 3
  EXPECT_EQ(percentile(d, 0.81), 10);
  EXPECT_EQ(percentile(d, 1), 10);
  // The same as the samples written out one by one, at every rank.
  const std::vector<double> flat = {2, 2, 2, 2, 2, 3, 3, 3, 10, 10};
  for (int i = 0; i <= 100; ++i)
    EXPECT_EQ(percentile(d, i / 100.0), percentile(flat, i / 100.0)) << i;
}

}  // namespace
}  // namespace doppel
