// The retargeting cost of retarget_window.h written the usual Ceres way: one auto-differentiated
// functor per residual (in the .cpp), SoftLOneLoss per joint or constraint, Ceres'
// sparse Levenberg–Marquardt. It is the reference that RetargetWindow's analytic Jacobians and
// banded solver are checked against (tests/solver), and the baseline its speed is measured
// against (bench/retarget_bench): it finds the same minimum; a 16-frame window takes it 1.5 s for
// three iterations, against 9 ms.
#pragma once

#include <optional>
#include <vector>

#include "solver/retarget_window.h"

namespace doppel::solver {

struct CeresRetargetResult {
  int iterations = 0;
  double final_cost = 0;  // in RetargetWindow::cost()'s scale
};

CeresRetargetResult retarget_with_ceres(const body::RestJoints& target_rest, const RetargetView& view,
                                        const RetargetWeights& weights, const std::vector<const SourceFrame*>& frames,
                                        std::vector<body::Pose>& corrections, const std::optional<Anchor>& anchor,
                                        int max_iterations = 50);

}  // namespace doppel::solver
