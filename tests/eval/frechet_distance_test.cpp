// The Fréchet distance against closed forms: commuting covariances, the 2×2 trace identity for
// non-commuting ones, and sample sets of known mean and covariance.
#include "eval/frechet_distance.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/error.h"

namespace doppel::eval {
namespace {

Eigen::Matrix2d rotated(double angle, double a, double b) {
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(angle).toRotationMatrix();
  return r * Eigen::Vector2d(a, b).asDiagonal() * r.transpose();
}

TEST(FrechetDistance, EqualGaussiansAreZeroApart) {
  const Eigen::Vector3d m(1, -2, 0.5);
  Eigen::Matrix3d c;
  c << 2, 0.3, 0.1, 0.3, 1, -0.2, 0.1, -0.2, 0.5;
  EXPECT_NEAR(frechet_distance(m, c, m, c), 0, 1e-12);
}

TEST(FrechetDistance, DiagonalCovariancesGiveTheSquaredRootDifferences) {
  const Eigen::Vector3d m1(0, 0, 0), m2(1, 2, 2);
  const Eigen::Vector3d a(4, 1, 9), b(1, 1, 16);
  // Σ (√a − √b)² = 1 + 0 + 1, plus ‖μ1 − μ2‖² = 9.
  EXPECT_NEAR(frechet_distance(m1, a.asDiagonal().toDenseMatrix(), m2, b.asDiagonal().toDenseMatrix()), 11, 1e-12);
}

TEST(FrechetDistance, NonCommutingCovariancesFollowTheTwoByTwoTraceIdentity) {
  // For 2×2 positive definite M, tr √M = √(tr M + 2 √det M); with M = Σ1^½ Σ2 Σ1^½:
  // tr M = tr(Σ1 Σ2), det M = det Σ1 · det Σ2.
  const Eigen::Matrix2d c1 = rotated(0.3, 4, 1), c2 = rotated(1.1, 0.5, 3);
  ASSERT_GT((c1 * c2 - c2 * c1).norm(), 0.1);  // they do not commute
  const double cross = std::sqrt((c1 * c2).trace() + 2 * std::sqrt(c1.determinant() * c2.determinant()));
  const Eigen::Vector2d m1(1, 1), m2(-1, 2);
  const double expected = 5 + c1.trace() + c2.trace() - 2 * cross;
  EXPECT_NEAR(frechet_distance(m1, c1, m2, c2), expected, 1e-10);
  EXPECT_NEAR(frechet_distance(m2, c2, m1, c1), expected, 1e-10);  // symmetric
}

TEST(FrechetDistance, SampleSetsUseTheirMeanAndUnbiasedCovariance) {
  // Four points on the axes: mean 0, covariance (2/3)·I with n − 1 = 3.
  const std::vector<Eigen::VectorXd> a = {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1),
                                          Eigen::Vector2d(0, -1)};
  std::vector<Eigen::VectorXd> shifted;
  for (const auto& v : a) shifted.push_back(v + Eigen::Vector2d(3, 4));
  EXPECT_NEAR(frechet_distance(a, shifted), 25, 1e-12);
  // Scaled by 2: covariance (8/3)·I, so the trace term is 2·(√(8/3) − √(2/3))² = 4/3.
  std::vector<Eigen::VectorXd> scaled;
  for (const auto& v : a) scaled.push_back(2 * v);
  EXPECT_NEAR(frechet_distance(a, scaled), 4.0 / 3, 1e-12);
}

TEST(FrechetDistance, TooFewOrMismatchedSamplesAreUsageErrors) {
  const std::vector<Eigen::VectorXd> one = {Eigen::Vector2d(1, 0)};
  const std::vector<Eigen::VectorXd> two = {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)};
  const std::vector<Eigen::VectorXd> three_d = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
  EXPECT_THROW(frechet_distance(one, two), UsageError);
  EXPECT_THROW(frechet_distance(two, three_d), UsageError);
}

}  // namespace
}  // namespace doppel::eval
