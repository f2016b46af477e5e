// The per-frame pose fit on synthetic landmarks of real motion capture, seen by a known camera.
#include "solver/pose_fit.h"

#include <cstdio>
#include <random>

#include <ceres/autodiff_cost_function.h>

#include <gtest/gtest.h>

#include "body/bvh_retarget.h"
#include "body/model.h"
#include "eval/landmark_synthesis.h"
#include "solver/motion_smoothing.h"
#include "solver/pose_costs.h"
#include "solver/types.h"

namespace doppel::solver {
namespace {

using doppel::testing::body_model;
using doppel::testing::shared;

JointPositions joints(const body::ShapedBody& s, const body::Pose& pose) {
  JointPositions out = joint_positions(s.joints, pose);
  for (Eigen::Vector3d& p : out) p = camera_from_motion() * p;
  return out;
}

struct Errors {
  double mpjpe_cm = 0, depth_pct = 0;
  int frames = 0;
};

// Fits every `step`-th frame of a take, each from the previous, and compares with the truth.
Errors fit_take(const char* file, const eval::NoiseOptions& noise, int step, int frames, const eval::Staging& staging) {
  const body::BodyModel& m = body_model();
  const body::ShapedBody s = m.shape();
  const io::Bvh bvh = io::read_bvh(shared(std::string("assets/mocap/") + file));
  const body::BvhRetarget drive(bvh, s, file);
  std::vector<body::Pose> take;
  for (int f = 0; f < frames && f * step < bvh.frame_count(); ++f) take.push_back(drive.pose(f * step));
  const std::vector<body::Pose> truth = eval::stage_motion(s, take, staging);
  const Camera camera = Camera::from_fov(1280, 720, 60);
  const eval::LandmarkSynthesis synth(m, s, camera);
  const PoseFitter fitter(m, camera);
  Errors e;
  body::Pose previous;
  bool have = false;
  for (size_t f = 0; f < truth.size(); ++f) {
    const Observation o = observe(synth.noisy(truth[f], noise, static_cast<int64_t>(f)), camera, 0.2);
    const PoseFitResult r = fitter.fit(o, have ? &previous : nullptr);
    EXPECT_TRUE(r.ok) << "frame " << f << ": " << r.message;
    if (!r.ok) continue;
    previous = r.pose;
    have = true;
    const auto a = joints(s, r.pose), b = joints(s, truth[f]);
    double sum = 0;
    const Eigen::Vector3d ha = 0.5 * (a[body::left_hip] + a[body::right_hip]), hb = 0.5 * (b[body::left_hip] + b[body::right_hip]);
    for (int j = 0; j < body::kJointCount; ++j) sum += ((a[j] - ha) - (b[j] - hb)).norm();
    e.mpjpe_cm += 100 * sum / body::kJointCount;
    e.depth_pct += 100 * std::abs(ha.z() - hb.z()) / hb.z();
    ++e.frames;
  }
  e.mpjpe_cm /= std::max(1, e.frames);
  e.depth_pct /= std::max(1, e.frames);
  std::printf("%s: %d frames, MPJPE %.2f cm, depth error %.2f %% (noise %.1f px, %.1f cm world, dropout %.2f)\n",
              file, e.frames, e.mpjpe_cm, e.depth_pct, noise.pixel_sigma, 100 * noise.world_sigma, noise.dropout);
  return e;
}

TEST(PoseFit, ExactLandmarksGiveTheTruePose) {
  const Errors e = fit_take("cmu_02_02_walk.bvh", {}, 8, 40, {5.0, 1.0, 30});
  EXPECT_LT(e.mpjpe_cm, 1.0);
  EXPECT_LT(e.depth_pct, 1.0);
}

TEST(PoseFit, NoisyWalkWithinThreeCentimetres) {
  const Errors e = fit_take("cmu_02_02_walk.bvh", {2.0, 0.03, 0.05, 7}, 4, 75, {5.0, 1.0, 30});
  EXPECT_LT(e.mpjpe_cm, 3.0);
  EXPECT_LT(e.depth_pct, 5.0);
}


// The closed-form Jacobian of the landmark residuals against automatic differentiation of the same
// functor, on noisy landmarks with some dropped (zero rows) and some robustified hard, at poses
// near and far from the one that made them.
TEST(PoseFit, LandmarkJacobianInClosedFormMatchesAutomaticDifferentiation) {
  const body::BodyModel& m = body_model();
  const body::ShapedBody s = m.shape();
  const io::Bvh bvh = io::read_bvh(shared("assets/mocap/cmu_02_02_walk.bvh"));
  const body::BvhRetarget drive(bvh, s, "walk");
  const Camera camera = Camera::from_fov(1280, 720, 60);
  const eval::LandmarkSynthesis synth(m, s, camera);
  const std::vector<body::Pose> truth = eval::stage_motion(s, {drive.pose(30)}, {5.0, 1.0, 30});
  const Observation o = observe(synth.noisy(truth[0], {4.0, 0.05, 0.2, 3}, 0), camera, 0.2);
  ASSERT_LT(o.used(), pose_landmark_count);
  const std::vector<body::Landmark> set = body::landmarks(m, body::LandmarkSet::blazepose33);
  const LandmarkBody lb(m, set, s);
  const LandmarkCost cost{lb, camera, o, 0.01 * image_extent(o), 0.05};
  const LandmarkCostFunction closed(cost);
  const ceres::AutoDiffCostFunction<LandmarkCost, LandmarkCost::kResiduals, body::kPoseSize> automatic(
      new LandmarkCost(cost));
  std::mt19937 rng(11);
  std::normal_distribution<double> jitter(0, 0.3);
  for (int trial = 0; trial < 4; ++trial) {
    body::Pose x = truth[0];
    if (trial > 0)
      for (int k = 0; k < body::kPoseSize; ++k) x[k] += jitter(rng) * trial / 3;
    const double* parameters[] = {x.data()};
    Eigen::Matrix<double, LandmarkCost::kResiduals, 1> ra, rb;
    Eigen::Matrix<double, LandmarkCost::kResiduals, body::kPoseSize, Eigen::RowMajor> ja, jb;
    double* jacobians_a[] = {ja.data()};
    double* jacobians_b[] = {jb.data()};
    ASSERT_TRUE(closed.Evaluate(parameters, ra.data(), jacobians_a));
    ASSERT_TRUE(automatic.Evaluate(parameters, rb.data(), jacobians_b));
    EXPECT_LT((ra - rb).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_LT((ja - jb).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, jb.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_GT(jb.cwiseAbs().maxCoeff(), 1.0);
    Eigen::Matrix<double, LandmarkCost::kResiduals, 1> rc;
    ASSERT_TRUE(closed.Evaluate(parameters, rc.data(), nullptr));
    EXPECT_LT((rc - ra).cwiseAbs().maxCoeff(), 1e-12);  // a Jet divides by multiplying with the inverse
  }
}

}  // namespace
}  // namespace doppel::solver
