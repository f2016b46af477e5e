// The summary figures every report gives, against their definitions.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "eval/statistics.h"

namespace doppel::eval {
namespace {

TEST(Statistics, MeanAndMaxOfAKnownSample) {
  const std::vector<double> v = {5, 1, 4, 2, 3};
  EXPECT_EQ(mean(v), 3);
  EXPECT_EQ(max(v), 5);
  EXPECT_EQ(mean({}), 0);
}

TEST(Statistics, StreamedCorrelationIsPearsons) {
  Correlation line, opposite, none;
  for (int i = 0; i < 10; ++i) {
    line.add(i, 3 * i + 1);
    opposite.add(i, -0.5 * i);
  }
  EXPECT_NEAR(line.correlation(), 1, 1e-12);
  EXPECT_NEAR(opposite.correlation(), -1, 1e-12);
  none.add(1, 2);
  EXPECT_EQ(none.correlation(), 0);  // one pair says nothing
  none.add(1, 5);
  EXPECT_EQ(none.correlation(), 0);  // a constant series

  // Against the two-pass textbook formula, on values far from zero where a naive sum of squares
  // would lose its digits.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> a, b;
  Correlation streamed;
  for (int i = 0; i < 1000; ++i) {
    a.push_back(1e6 + noise(rng));
    b.push_back(0.6 * (a.back() - 1e6) + 0.8 * noise(rng) - 2e5);
    streamed.add(a.back(), b.back());
  }
  const double ma = mean(a), mb = mean(b);
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  EXPECT_NEAR(streamed.correlation(), ab / std::sqrt(aa * bb), 1e-9);
  EXPECT_NEAR(streamed.correlation(), 0.6, 0.05);
}

}  // namespace
}  // namespace doppel::eval
