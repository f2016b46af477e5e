// Retargeting quality on real motion capture, as the paper's Table 2 measures it: a take played
// by one build, retargeted onto another of very different stature, the source's foot contacts
// pinned; the 2D figures are through a 1280 × 720, 60° camera 5 m in front of the take. Shared by
// the integration test (one take, one pair, constraints in pixels) and the e2e study (the rest).
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "retarget_scene.h"
#include "eval/retarget_evaluation.h"
#include "solver/user_constraints.h"

namespace doppel::testing {

using eval::RetargetReport;

inline RetargetReport offline(const RetargetScene& s, std::vector<solver::RetargetedFrame>* out = nullptr) {
  const solver::RetargetOptions o;

  const auto result = solver::retarget_motion(s.target.joints, s.view, s.frames, o);
  if (out) *out = result;
  return eval::evaluate_retarget(s.target.joints, s.view, s.frames, result, {}, -1, Eigen::Vector3d::UnitY());
}

inline const eval::ConstraintErrors& group(const RetargetReport& r, const std::string& name) {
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

// Stable test names: the take and which way the stature changes.
inline std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const std::string way = std::string(info.param.source) == kTallShape ? "_tall_onto_short" : "_short_onto_tall";
  return info.param.take + way;
}

inline void check_quality(const Case& c) {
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

// The boxing take (in place): the source's hands reach where a shorter target's cannot.
inline RetargetScene boxing() { return retarget_scene("boxing_toes", kTallShape, kShortShape, 300); }

inline void add(RetargetScene& s, const std::vector<solver::UserConstraint>& given) {
  for (size_t k = 0; k < s.frames.size(); ++k)
    for (auto& c : solver::user_constraints_at(given, k, s.target.joints, s.source_joints[k], s.view))
      s.frames[k].constraints.push_back(c);
}

}  // namespace doppel::testing
