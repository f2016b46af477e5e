#include "solver/shape_consensus.h"

#include <algorithm>
#include <cmath>

#include "body/shape_fit.h"

namespace doppel::solver {

using namespace body;

namespace {

// The mean of the middle half: robust to outliers, and unbiased for a symmetric distribution
// (a plain median is not the mean of the skewed squared distances).
double mean_of_middle(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t lo = v.size() / 4, hi = std::max(lo + 1, v.size() - v.size() / 4);
  double sum = 0;
  for (size_t i = lo; i < hi; ++i) sum += v[i];
  return sum / static_cast<double>(hi - lo);
}

}  // namespace

const std::vector<ShapeConsensus::Measure>& ShapeConsensus::measures() {
  static const std::vector<Measure> all = {
      {{11}, {12}, {left_shoulder}, {right_shoulder}, 0},                                     // shoulder width
      {{23}, {24}, {left_hip}, {right_hip}, 1},                                               // hip width
      {{11}, {13}, {left_shoulder}, {left_elbow}, 2},  {{12}, {14}, {right_shoulder}, {right_elbow}, 2},  // upper arms
      {{13}, {15}, {left_elbow}, {left_wrist}, 3},     {{14}, {16}, {right_elbow}, {right_wrist}, 3},     // forearms
      {{23}, {25}, {left_hip}, {left_knee}, 4},        {{24}, {26}, {right_hip}, {right_knee}, 4},        // thighs
      {{25}, {27}, {left_knee}, {left_ankle}, 5},      {{26}, {28}, {right_knee}, {right_ankle}, 5},      // shins
      {{11, 12}, {23, 24}, {left_shoulder, right_shoulder}, {left_hip, right_hip}, 6},        // torso
  };
  return all;
}

void ShapeConsensus::add(const Observation& o) {
  samples_.resize(7);
  bool any = false;
  auto seen = [&](const std::vector<int>& set) {
    for (int i : set)
      if (o.weight[i] < min_weight_) return false;
    return true;
  };
  auto mid = [&](const std::vector<int>& set) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i : set) sum += o.world[i];
    return Eigen::Vector3d(sum / static_cast<double>(set.size()));
  };
  for (const Measure& m : measures())
    if (seen(m.landmarks_a) && seen(m.landmarks_b)) {
      samples_[m.group].push_back((mid(m.landmarks_a) - mid(m.landmarks_b)).squaredNorm());
      any = true;
    }
  frames_ += any;
  if (last_.size() == 2)
    for (int i : {11, 12, 23, 24})
      if (std::min({o.weight[i], last_[0].weight[i], last_[1].weight[i]}) >= min_weight_)
        wobble_.push_back((o.world[i] - 2 * last_[1].world[i] + last_[0].world[i]).squaredNorm());
  last_.push_back(o);
  if (last_.size() > 2) last_.erase(last_.begin());
}

ShapeConsensus::Estimate ShapeConsensus::estimate(const BodyModel& model, const Eigen::VectorXd& start,
                                                  double stature) const {
  // Per coordinate, a second difference of independent noise of variance σ² has variance 6σ²;
  // a squared distance between two noisy landmarks gains 2σ² per coordinate.
  double noise2 = 0;  // σ²
  if (wobble_.size() >= 8) noise2 = mean_of_middle(wobble_) / 18;
  ShapeGoal goal;
  for (size_t g = 0; g < samples_.size(); ++g) {
    if (samples_[g].empty()) continue;
    for (const Measure& m : measures()) {
      if (m.group != static_cast<int>(g)) continue;
      // A midpoint of two landmarks carries half their noise variance.
      const double noise = 3 * noise2 * (1.0 / m.landmarks_a.size() + 1.0 / m.landmarks_b.size());
      const double metres = std::sqrt(std::max(1e-6, mean_of_middle(samples_[g]) - noise));
      if (m.joints_a.size() == 1 && m.joints_b.size() == 1 && kJointParents[m.joints_b[0]] == m.joints_a[0])
        goal.bone_lengths[m.joints_b[0]] = metres;
      else
        goal.distances.push_back({m.joints_a, m.joints_b, metres});
    }
  }
  bool any = !goal.distances.empty();
  for (double l : goal.bone_lengths) any = any || !std::isnan(l);
  if (!any) return {std::isnan(stature) ? start : shape_of_stature(model, stature, start), 1};
  ShapeFitOptions options;
  options.tolerance = 0.005;  // a median of noisy landmarks is good to millimetres at best
  const Eigen::VectorXd proportions = fit_shape(model, goal, start, options);
  if (std::isnan(stature)) return {proportions, 1};
  // The landmarks' lengths are metric only for a body of average size (the detector cannot see
  // depth): keep their proportions, at the scale the given stature sets.
  const double scale = stature / model.shape(proportions).stature;
  for (double& l : goal.bone_lengths) l *= scale;  // NaN stays NaN
  for (JointDistance& d : goal.distances) d.metres *= scale;
  goal.stature = stature;
  return {fit_shape(model, goal, proportions, options), scale};
}

}  // namespace doppel::solver
