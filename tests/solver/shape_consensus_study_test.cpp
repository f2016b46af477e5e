// The source shape consensus on synthetic landmarks of a walk by bodies of random shapes: many
// consensus solves (the short test of its errors is shape_consensus_test.cpp).
#include "solver/shape_consensus.h"

#include <cstdio>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "body/bvh_retarget.h"
#include "body/shape_fit.h"
#include "core/error.h"
#include "body/model.h"
#include "eval/landmark_synthesis.h"

namespace doppel::solver {
namespace {

using doppel::testing::body_model;
using doppel::testing::shared;

// A body of a random shape (macro parameters anywhere in their range, measures within half of
// theirs) and the consensus of its noisy landmarks over two seconds of a walk.
struct Walker {
  body::ShapedBody truth;
  ShapeConsensus consensus;
};

Walker random_walker(std::mt19937& rng) {
  const body::BodyModel& m = body_model();
  static const io::Bvh bvh = io::read_bvh(shared("assets/mocap/cmu_02_02_walk.bvh"));
  const Camera camera = Camera::from_fov(1280, 720, 60);
  Eigen::VectorXd beta = m.shapes().defaults();
  for (int i = 0; i < beta.size(); ++i) {
    const auto& p = m.shapes().parameters()[i];
    const double span = i < 5 ? 1.0 : 0.5;
    const double mid = 0.5 * (p.min + p.max), half = 0.5 * (p.max - p.min) * span;
    beta[i] = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
  }
  Walker w{m.shape(beta), {}};
  const body::BvhRetarget drive(bvh, w.truth, "walk");
  std::vector<body::Pose> take;
  for (int f = 0; f < 60; ++f) take.push_back(drive.pose(40 + 4 * f));
  const auto staged = eval::stage_motion(w.truth, take, {5.0, 1.0, 30});
  const eval::LandmarkSynthesis synth(m, w.truth, camera);
  for (size_t f = 0; f < staged.size(); ++f)
    w.consensus.add(observe(synth.noisy(staged[f], {2.0, 0.03, 0.05, 3}, static_cast<int64_t>(f)), camera, 0.2));
  return w;
}

Eigen::Vector3d mid(const body::ShapedBody& s, const std::vector<int>& set) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int j : set) sum += s.joints[j];
  return sum / static_cast<double>(set.size());
}

TEST(ShapeConsensus, RecoversRandomShapesBoneLengths) {
  const body::BodyModel& m = body_model();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Walker w = random_walker(rng);
    const body::ShapedBody& truth = w.truth;
    const body::ShapedBody found = m.shape(w.consensus.estimate(m, m.shapes().defaults()).shape);
    double worst = 0;
    for (const auto& measure : ShapeConsensus::measures()) {
      const double want = (mid(truth, measure.joints_a) - mid(truth, measure.joints_b)).norm();
      const double got = (mid(found, measure.joints_a) - mid(found, measure.joints_b)).norm();
      // The torso is no bone: the walk's bent spine and collars shorten it by about 1 cm, and the
      // shape space ties it to the limbs; the bones and widths must be within 1.5 cm.
      const bool torso = measure.joints_a.size() == 2;
      if (!torso) worst = std::max(worst, std::abs(got - want));
      EXPECT_LT(std::abs(got - want), torso ? 0.03 : 0.015) << "trial " << trial << " " << body::kJointNames[measure.joints_a[0]] << "–"
                                             << body::kJointNames[measure.joints_b[0]];
    }
    std::printf("trial %d: stature %.3f m (found %.3f m), worst bone or width off by %.2f cm\n", trial, truth.stature,
                found.stature, 100 * worst);
  }
}

// Landmarks measure a body only up to scale (a detector's world landmarks are of about average
// size): with a stature given, here 8 % more than the truth's, the consensus keeps the measured
// proportions at that size.
TEST(ShapeConsensus, AGivenStatureScalesTheMeasuredProportions) {
  const body::BodyModel& m = body_model();
  std::mt19937 rng(5);
  const Walker w = random_walker(rng);
  constexpr double kScale = 1.08;
  const ShapeConsensus::Estimate estimate = w.consensus.estimate(m, m.shapes().defaults(), kScale * w.truth.stature);
  const body::ShapedBody found = m.shape(estimate.shape);
  EXPECT_NEAR(found.stature, kScale * w.truth.stature, 0.01);
  // The landmarks are the truth's, so they are to be scaled by about kScale to be the shape's.
  EXPECT_NEAR(estimate.landmark_scale, kScale, 0.05);
  for (const auto& measure : ShapeConsensus::measures()) {
    if (measure.joints_a.size() == 2) continue;  // the torso: see above
    const double want = kScale * (mid(w.truth, measure.joints_a) - mid(w.truth, measure.joints_b)).norm();
    const double got = (mid(found, measure.joints_a) - mid(found, measure.joints_b)).norm();
    EXPECT_NEAR(got, want, 0.02) << body::kJointNames[measure.joints_a[0]] << "–" << body::kJointNames[measure.joints_b[0]];
  }
}

}  // namespace
}  // namespace doppel::solver
