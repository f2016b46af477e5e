// Retargeting quality on real motion capture, as the paper's Table 2 measures it: a take played
// by one build, retargeted onto another of very different stature, the source's foot contacts
// pinned; the 2D figures are through a 1280 × 720, 60° camera 5 m in front of the take.
#include <gtest/gtest.h>

#include <cstdio>

#include "retarget_scene.h"
#include "eval/retarget_evaluation.h"
#include "solver/user_constraints.h"

namespace doppel::testing {
namespace {

using eval::RetargetReport;

RetargetReport offline(const RetargetScene& s, std::vector<solver::RetargetedFrame>* out = nullptr) {
  const solver::RetargetOptions o;

  const auto result = solver::retarget_motion(s.target.joints, s.view, s.frames, o);
  if (out) *out = result;
  return eval::evaluate_retarget(s.target.joints, s.view, s.frames, result, {}, -1, Eigen::Vector3d::UnitY());
}

const eval::ConstraintErrors& group(const RetargetReport& r, const std::string& name) {
  for (const auto& g : r.constraints)
    if (g.group == name) return g;
  throw std::runtime_error("no " + name + " constraints in the report");
}

struct Case {
  const char* take;
  const char* source;
  const char* target;
};

class RetargetQuality : public ::testing::TestWithParam<Case> {};

TEST_P(RetargetQuality, PinsTheFeetAndKeepsTheMotion) {
  const Case c = GetParam();
  const RetargetScene s = retarget_scene(c.take, c.source, c.target, 300);  // at most 10 s
  const RetargetReport r = offline(s);
  std::printf("%s %.2f m -> %.2f m\n%s", c.take, s.source.stature, s.target.stature, r.summary().c_str());
  const auto& feet = group(r, "feet_3d");
  ASSERT_GT(feet.samples, 20);
  EXPECT_LT(feet.retarget_cm, 2.0);
  EXPECT_GE(feet.direct_cm, 5 * feet.retarget_cm);
  EXPECT_LT(feet.retarget_px, 3.0);
  EXPECT_GE(feet.direct_px, 5 * feet.retarget_px);
  EXPECT_GE(r.velocity_correlation, 0.95);
  EXPECT_LT(r.foot_drift_cm_max, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Cmu, RetargetQuality,
                         ::testing::Values(Case{"cmu_02_02_walk", kTallShape, kShortShape},
                                           Case{"cmu_02_02_walk", kShortShape, kTallShape},
                                           Case{"cmu_01_01_jumps", kTallShape, kShortShape},
                                           Case{"cmu_01_01_jumps", kShortShape, kTallShape},
                                           Case{"cmu_10_01", kTallShape, kShortShape},
                                           Case{"cmu_10_01", kShortShape, kTallShape}));


// The boxing take (in place): the source's hands reach where a shorter target's cannot.
RetargetScene boxing() { return retarget_scene("boxing_toes", kTallShape, kShortShape, 300); }

void add(RetargetScene& s, const std::vector<solver::UserConstraint>& given) {
  for (size_t k = 0; k < s.frames.size(); ++k)
    for (auto& c : solver::user_constraints_at(given, k, s.target.joints, s.source_joints[k], s.view))
      s.frames[k].constraints.push_back(c);
}

TEST(RetargetConstraints, AHandOnWhatTheSourceTouchedIsHonouredAndTheRestBarelyChanges) {
  // "The left hand touches the bag in frames 100–115": where the source's hand really was.
  RetargetScene s = boxing();
  std::vector<solver::RetargetedFrame> without;
  offline(s, &without);
  add(s, {{body::left_wrist, 100, 115, solver::ConstraintKind::position_3d, std::nullopt, std::nullopt}});
  std::vector<solver::RetargetedFrame> with;
  const RetargetReport r = offline(s, &with);
  std::printf("%s", r.summary().c_str());
  const auto& hand = group(r, "file_3d");
  EXPECT_EQ(hand.samples, 16);
  EXPECT_LT(hand.retarget_cm, 1.0);
  EXPECT_LT(hand.retarget_cm_max, 2.5);
  EXPECT_GT(hand.start_cm, 10.0);  // the shorter arm really falls short
  EXPECT_LT(group(r, "feet_3d").retarget_cm, 2.0);
  // A second away from the stretch, and on the legs and the other arm, little changes.
  double far = 0, others = 0;
  int far_n = 0, others_n = 0;
  for (size_t k = 0; k < with.size(); ++k) {
    const auto a = solver::joint_positions(s.target.joints, with[k].target.pose);
    const auto b = solver::joint_positions(s.target.joints, without[k].target.pose);
    for (int j = 0; j < body::kJointCount; ++j) {
      const double d = (a[j] - b[j]).norm();
      if (k < 70 || k > 145) far += d, ++far_n;
      if (j == body::left_ankle || j == body::right_ankle || j == body::right_wrist) others += d, ++others_n;
    }
  }
  std::printf("change: a second away %.2f cm; ankles and the other wrist %.2f cm\n", 100 * far / far_n,
              100 * others / others_n);
  EXPECT_LT(far / far_n, 0.01);
  EXPECT_LT(others / others_n, 0.01);
}

TEST(RetargetConstraints, AnImageConstraintIsHonouredInPixels) {
  // The right hand seen 40 px to the right of where the source's was, frames 100–110.
  RetargetScene s = boxing();
  std::vector<solver::UserConstraint> seen;
  for (int k = 100; k <= 110; ++k) {
    const Eigen::Vector3d c = s.view.camera_from_motion * s.source_joints[k][body::right_wrist];
    const Eigen::Vector2d px(s.view.camera.fx * c.x() / c.z() + s.view.camera.cx + 40,
                             s.view.camera.fy * c.y() / c.z() + s.view.camera.cy);
    seen.push_back({body::right_wrist, k, k, solver::ConstraintKind::image_2d, std::nullopt, px});
  }
  add(s, seen);
  const RetargetReport r = offline(s);
  std::printf("%s", r.summary().c_str());
  const auto& image = group(r, "file_2d");
  EXPECT_EQ(image.samples, 11);
  EXPECT_LT(image.retarget_px, 3.0);
  EXPECT_GT(image.start_px, 30.0);
}

}  // namespace
}  // namespace doppel::testing