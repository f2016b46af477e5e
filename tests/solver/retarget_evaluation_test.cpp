// Retargeting quality on real motion capture (retarget_quality.h): one take and pair, and a user's
// constraint in pixels. The other takes and pairs, and a hand held where the source's was, are the
// e2e study (retarget_evaluation_study_test.cpp); they run the same code.
#include "retarget_quality.h"

namespace doppel::testing {
namespace {

TEST_P(RetargetQuality, PinsTheFeetAndKeepsTheMotion) { check_quality(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Cmu, RetargetQuality,
                         ::testing::Values(Case{"cmu_02_02_walk", kTallShape, kShortShape}),
                         case_name);

TEST(RetargetConstraints, AnImageConstraintIsHonouredInPixels) {
  // The right hand seen 40 px to the right of where the source's was, frames 100–110.
  RetargetScene s = boxing();
  std::vector<solver::UserConstraint> seen;
  for (int k = 100; k <= 110; ++k) {
    const Eigen::Vector3d c = s.view.camera_from_motion * s.source_joints[k][body::right_wrist];
    const Eigen::Vector2d px(s.view.camera.fx * c.x() / c.z() + s.view.camera.cx + 40,
                             s.view.camera.fy * c.y() / c.z() + s.view.camera.cy);
    seen.push_back({body::right_wrist, k, k, ConstraintKind::image_2d, std::nullopt, px});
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
