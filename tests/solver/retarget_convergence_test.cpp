// doppel's retargeting solve against the Ceres reference (tests/support) from the same start: the
// same minimum.
#include <gtest/gtest.h>

#include "retarget_scene.h"
#include "tests/support/retarget_ceres.h"

namespace doppel::testing {
namespace {

using solver::SourceFrame;

const RetargetScene& walk() {
  static const RetargetScene s = retarget_scene("cmu_02_02_walk", kTallShape, kShortShape);
  return s;
}

TEST(RetargetWindow, ReachesTheMinimumCeresFinds) {
  // Ceres (auto-differentiated, sparse LM) on the same cost: the analytic Jacobians and the
  // banded solve must land on its minimum. Frames 20–25 of the walk, tied to an anchor, with the
  // foot pins plus a 3D and a 2D hand constraint. The displacement terms' L1 zone is widened to
  // 5 mm: at the default 0.2 mm the cost is nearly non-smooth, its minimum flat, and two solvers
  // creep toward it differently (there they agree to 5e-4 of the cost).
  const RetargetScene& s = walk();
  solver::RetargetWeights weights;
  weights.velocity_scale = 0.005;
  std::vector<SourceFrame> window_frames(s.frames.begin() + 21, s.frames.begin() + 26);
  window_frames[2].constraints.push_back(
      {{body::left_wrist, s.target.joints[body::left_wrist], "left_wrist"},
       ConstraintKind::position_3d,
       window_frames[2].joints[body::left_wrist] + Eigen::Vector3d(0.1, 0, 0)});
  Constraint image{{body::right_wrist, s.target.joints[body::right_wrist], "right_wrist"},
                   ConstraintKind::image_2d};
  image.pixel = Eigen::Vector2d(700, 300);
  window_frames[4].constraints.push_back(image);
  std::vector<const SourceFrame*> frames;
  for (const SourceFrame& f : window_frames) frames.push_back(&f);
  const solver::Anchor anchor{solver::joint_positions(s.target.joints, s.frames[20].pose), s.frames[20].joints};

  solver::RetargetWindow window(s.target.joints, s.view, weights);
  std::vector<body::Pose> ours(frames.size(), body::Pose::Zero()), ceres(frames.size(), body::Pose::Zero());
  const auto stats = window.solve(frames, ours, anchor, {100, 1e-14, {}});
  const auto reference = solver::retarget_with_ceres(s.target.joints, s.view, weights, frames, ceres, anchor, 200);
  EXPECT_NEAR(window.cost(frames, ceres, anchor), reference.final_cost, 1e-9 * reference.final_cost);
  EXPECT_LT(stats.final_cost, 0.9 * stats.initial_cost);
  EXPECT_LT(stats.final_cost, (1 + 1e-4) * reference.final_cost);
  // The minimum is flat along some directions: the poses may differ by millimetres there.
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto a = solver::joint_positions(s.target.joints, frames[k]->pose + ours[k]);
    const auto b = solver::joint_positions(s.target.joints, frames[k]->pose + ceres[k]);
    for (int j = 0; j < body::kJointCount; ++j) EXPECT_LT((a[j] - b[j]).norm(), 3e-3) << "frame " << k << " joint " << j;
  }
}

}  // namespace
}  // namespace doppel::testing
