// Streaming retargeting against the whole-sequence solve on real motion capture (a take played
// by one build, retargeted onto another of very different stature, the source's foot contacts
// pinned): the frame-by-frame solve with a one-second lookahead follows the offline one.
#include <gtest/gtest.h>

#include <cstdio>

#include "retarget_scene.h"

namespace doppel::testing {
namespace {

std::vector<solver::RetargetedFrame> streaming(const RetargetScene& s, int lookahead) {
  solver::RetargetOptions o;
  o.lookahead = lookahead;
  solver::Retargeter r(s.target.joints, s.view, s.motion.fps, o);
  std::vector<solver::RetargetedFrame> out;
  for (const auto& f : s.frames)
    if (auto x = r.push(f)) out.push_back(*x);
  for (auto& x : r.finish()) out.push_back(x);
  return out;
}

TEST(RetargetStreaming, HalfWindowLookaheadMatchesTheWholeSequenceSolve) {
  // The walk, and the first 10 s of the jumps (five jumps, long flights with no foot pinned).
  for (const char* take : {"cmu_02_02_walk", "cmu_01_01_jumps"}) {
    const RetargetScene s = retarget_scene(take, kTallShape, kShortShape, 300);
    const auto whole = solver::retarget_motion(s.target.joints, s.view, s.frames, solver::RetargetOptions{});
    const auto live = streaming(s, 30);
    ASSERT_EQ(live.size(), whole.size());
    // Per frame, the mean joint distance (as MPJPE is), and the farthest joint anywhere.
    double worst_frame = 0, worst_joint = 0, sum = 0;
    for (size_t k = 0; k < live.size(); ++k) {
      const auto a = solver::joint_positions(s.target.joints, live[k].target.pose);
      const auto b = solver::joint_positions(s.target.joints, whole[k].target.pose);
      double frame = 0;
      for (int j = 0; j < body::kJointCount; ++j) {
        const double d = (a[j] - b[j]).norm();
        frame += d / body::kJointCount;
        worst_joint = std::max(worst_joint, d);
      }
      worst_frame = std::max(worst_frame, frame);
      sum += frame;
    }
    std::printf("%s: streaming L = 30 vs offline: mean %.3f cm, worst frame %.2f cm, worst joint %.2f cm\n", take,
                100 * sum / live.size(), 100 * worst_frame, 100 * worst_joint);
    EXPECT_LT(worst_frame, 0.01) << take;
    EXPECT_LT(worst_joint, 0.03) << take;
  }
}
}  // namespace
}  // namespace doppel::testing
