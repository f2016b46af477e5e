// Retargeting quality on real motion capture (retarget_quality.h), the study: every take and pair
// but the one the integration test runs, and a hand held where the source's really was.
#include "retarget_quality.h"

namespace doppel::testing {
namespace {

TEST_P(RetargetQuality, PinsTheFeetAndKeepsTheMotion) { check_quality(GetParam()); }

INSTANTIATE_TEST_SUITE_P(CmuStudy, RetargetQuality,
                         ::testing::Values(Case{"cmu_02_02_walk", kShortShape, kTallShape},
                                           Case{"cmu_01_01_jumps", kTallShape, kShortShape},
                                           Case{"cmu_01_01_jumps", kShortShape, kTallShape},
                                           Case{"cmu_10_01", kTallShape, kShortShape},
                                           Case{"cmu_10_01", kShortShape, kTallShape}),
                         case_name);

TEST(RetargetConstraints, AHandOnWhatTheSourceTouchedIsHonouredAndTheRestBarelyChanges) {
  // "The left hand touches the bag in frames 100–115": where the source's hand really was.
  RetargetScene s = boxing();
  std::vector<solver::RetargetedFrame> without;
  offline(s, &without);
  add(s, {{body::left_wrist, 100, 115, ConstraintKind::position_3d, std::nullopt, std::nullopt}});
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

}  // namespace
}  // namespace doppel::testing
