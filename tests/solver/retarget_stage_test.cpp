// The Retarget stage on its own: packets carrying a known source motion (the CMU walk), as the Fit
// stage hands them on.
#include <gtest/gtest.h>

#include "retarget_scene.h"
#include "core/error.h"
#include "eval/retarget_evaluation.h"
#include "solver/retarget_stage.h"

namespace doppel::testing {
namespace {

// The scene's motion frame M shares the body frame (y up, floor y = 0); in the camera frame that
// floor is n = (0, −1, 0), d = 0.
std::vector<PacketPtr> packets(const RetargetScene& s, int lost_from, int lost_to) {
  std::vector<PacketPtr> out;
  for (size_t k = 0; k < s.motion.frames.size(); ++k) {
    auto p = std::make_unique<FramePacket>();
    p->index = static_cast<int64_t>(k);
    p->pts = k / s.motion.fps;
    BodyFit fit;
    const bool lost = int(k) >= lost_from && int(k) <= lost_to;
    fit.status = lost ? FitStatus::lost : FitStatus::fitted;
    if (!lost) fit.pose = s.motion.frames[k].pose;
    fit.shape = s.source.beta;
    fit.shape_frozen = true;
    fit.contacts = s.contacts[k];
    fit.floor = Eigen::Vector4d(0, -1, 0, 0);
    fit.floor_known = true;
    p->fit = fit;
    out.push_back(std::move(p));
  }
  return out;
}

TEST(RetargetStage, HoldsItsLookaheadAndRetargetsEveryFrameOntoTheTarget) {
  const RetargetScene s = retarget_scene("cmu_02_02_walk", kTallShape, kShortShape);
  const body::BodyModel& model = body_model();
  solver::RetargetStageOptions options;
  options.target_shape = s.target.beta;
  options.retarget.lookahead = 10;
  solver::RetargetStage stage(model, options);
  VideoInfo info;
  info.width = 1280;
  info.height = 720;
  info.fps = Rational{30, 1};
  info.camera = Camera::from_fov(1280, 720, 60);
  stage.open(info);
  eval::RetargetScorer scorer(stage.target().joints, stage.view(), 10);

  std::vector<PacketPtr> out;
  const Emit emit = [&](PacketPtr p) { out.push_back(std::move(p)); };
  auto in = packets(s, 40, 44);
  const size_t n = in.size();
  for (size_t k = 0; k < n; ++k) {
    stage.process(std::move(in[k]), emit);
    EXPECT_EQ(out.size(), k >= 10 ? k - 9 : 0) << "after packet " << k;
  }
  stage.flush(emit);
  ASSERT_EQ(out.size(), n);

  const solver::FootPoints target_feet(model, s.target);
  int planted = 0;
  for (size_t k = 0; k < n; ++k) {
    ASSERT_EQ(out[k]->index, static_cast<int64_t>(k));
    ASSERT_TRUE(out[k]->target);
    const TargetBody& t = *out[k]->target;
    EXPECT_EQ(t.shape, s.target.beta);
    // Each packet carries the source frame it was made from, for the figures below.
    EXPECT_EQ(t.source.valid, k < 40 || k > 44) << k;
    EXPECT_EQ(t.constraints, static_cast<int>(t.source.constraints.size())) << k;
    EXPECT_LT((t.source.up - Eigen::Vector3d::UnitY()).norm(), 1e-12) << k;
    scorer.add(t);
    if (k >= 40 && k <= 44) {
      EXPECT_EQ(t.pose.size(), 0) << "frame " << k << " had no source pose";
      continue;
    }
    ASSERT_EQ(t.pose.size(), body::kPoseSize) << k;
    EXPECT_GT((t.pose - s.motion.frames[k].pose).norm(), 1e-3) << "frame " << k << " not corrected";
    // Where the source's heel or toe rested, the target's sits on the floor at its own height.
    const solver::FootPositions feet = target_feet.positions(body::Pose(t.pose));
    for (int i = 0; i < solver::kFootPoints; ++i)
      if (s.contacts[k][i]) {
        EXPECT_NEAR(feet[i].y(), target_feet.rest_heights()[i], 0.015) << "frame " << k << " point " << i;
        ++planted;
      }
    EXPECT_EQ(t.constraints, std::count(s.contacts[k].begin(), s.contacts[k].end(), true)) << k;
  }
  EXPECT_GT(planted, 60);

  // The figures scored from the packets say what the checks above say: the feet kept, where direct
  // transfer misses them.
  const eval::RetargetReport report = scorer.report();
  EXPECT_EQ(report.frames, static_cast<int>(n));
  EXPECT_EQ(report.gaps, 5);
  ASSERT_FALSE(report.constraints.empty());
  EXPECT_EQ(report.constraints[0].group, "feet_3d");
  EXPECT_EQ(report.constraints[0].samples, planted);
  EXPECT_LT(report.constraints[0].retarget_cm_max, 1.5);
  EXPECT_GT(report.constraints[0].direct_cm, 3 * report.constraints[0].retarget_cm);
}

TEST(RetargetStage, ALookaheadBeyondTheWindowIsAUsageError) {
  solver::RetargetStageOptions options;
  options.target_shape = body_model().shapes().defaults();
  options.retarget.lookahead = 90;
  solver::RetargetStage stage(body_model(), options);
  VideoInfo info;
  info.width = 640;
  info.height = 480;
  info.fps = Rational{30, 1};
  info.camera = Camera::from_fov(640, 480, 60);
  EXPECT_THROW(stage.open(info), UsageError);
}

}  // namespace
}  // namespace doppel::testing
