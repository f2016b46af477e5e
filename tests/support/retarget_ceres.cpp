#include "tests/support/retarget_ceres.h"

#include <memory>

#include <ceres/ceres.h>

namespace doppel::solver {

namespace {

using body::kJointCount;
using body::kPoseSize;

// Joint j (or, with `effector`, a point it carries) of the target posed at θ^s + e.
template <class T>
body::Vec3<T> target_point(const body::RestJoints& rest, const body::Pose& source, const T* e, int j,
                           const Eigen::Vector3d* effector = nullptr) {
  std::array<T, kPoseSize> pose;
  for (int i = 0; i < kPoseSize; ++i) pose[i] = T(source[i]) + e[i];
  std::array<body::Rigid<T>, kJointCount> t;
  body::forward_kinematics(rest, pose.data(), t.data());
  return t[j] * (effector ? effector->cast<T>() : rest[j].cast<T>()).eval();
}

struct CorrectionCost {
  body::Pose w;
  template <class T>
  bool operator()(const T* e, T* r) const {
    for (int i = 0; i < kPoseSize; ++i) r[i] = T(w[i]) * e[i];
    return true;
  }
};

// ΔP_j^t − ΔP_j^s from a free frame (or a fixed anchor position) to the next.
struct DisplacementCost {
  const body::RestJoints* rest;
  body::Pose before_pose, pose;
  Eigen::Vector3d source_step;
  int joint;
  template <class T>
  bool operator()(const T* before, const T* e, T* r) const {
    const body::Vec3<T> step = target_point(*rest, pose, e, joint) - target_point(*rest, before_pose, before, joint);
    for (int a = 0; a < 3; ++a) r[a] = step[a] - T(source_step[a]);
    return true;
  }
};

struct AnchoredDisplacementCost {
  const body::RestJoints* rest;
  body::Pose pose;
  Eigen::Vector3d anchor_target, source_step;
  int joint;
  template <class T>
  bool operator()(const T* e, T* r) const {
    const body::Vec3<T> p = target_point(*rest, pose, e, joint);
    for (int a = 0; a < 3; ++a) r[a] = p[a] - T(anchor_target[a]) - T(source_step[a]);
    return true;
  }
};

struct ConstraintCost {
  const body::RestJoints* rest;
  const RetargetView* view;
  body::Pose pose;
  Constraint c;
  template <class T>
  bool operator()(const T* e, T* r) const {
    const body::Vec3<T> p = target_point(*rest, pose, e, c.effector.joint, &c.effector.rest);
    if (c.kind == ConstraintKind::position_3d) {
      for (int a = 0; a < 3; ++a) r[a] = p[a] - T(c.position[a]);
    } else {
      const body::Vec3<T> q = view->camera_from_motion.linear().cast<T>() * p +
                              view->camera_from_motion.translation().cast<T>();
      const Camera& k = view->camera;
      r[0] = q[0] - q[2] * T((c.pixel.x() - k.cx) / k.fx);
      r[1] = q[1] - q[2] * T((c.pixel.y() - k.cy) / k.fy);
      r[2] = T(0);
    }
    return true;
  }
};

ceres::LossFunction* loss(double scale, double lambda) {
  return new ceres::ScaledLoss(new ceres::SoftLOneLoss(scale), lambda, ceres::TAKE_OWNERSHIP);
}

}  // namespace

CeresRetargetResult retarget_with_ceres(const body::RestJoints& rest, const RetargetView& view,
                                        const RetargetWeights& weights, const std::vector<const SourceFrame*>& frames,
                                        std::vector<body::Pose>& corrections, const std::optional<Anchor>& anchor,
                                        int max_iterations) {
  const int n = static_cast<int>(frames.size());
  corrections.resize(n, body::Pose::Zero());
  const RetargetWindow window(rest, view, weights);
  ceres::Problem problem;
  for (int f = 0; f < n; ++f) {
    double* e = corrections[f].data();
    if (!frames[f]->valid) {
      corrections[f].setZero();
      continue;
    }
    const SourceFrame& s = *frames[f];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CorrectionCost, kPoseSize, kPoseSize>(
                                 new CorrectionCost{window.correction_weights()}),
                             nullptr, e);
    const bool linked = f > 0 ? frames[f - 1]->valid : anchor.has_value();
    for (int j = 0; linked && j < kJointCount; ++j) {
      if (f > 0) {
        const SourceFrame& b = *frames[f - 1];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DisplacementCost, 3, kPoseSize, kPoseSize>(
                                     new DisplacementCost{&rest, b.pose, s.pose, s.joints[j] - b.joints[j], j}),
                                 loss(weights.velocity_scale, weights.lambda_velocity), corrections[f - 1].data(), e);
      } else {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AnchoredDisplacementCost, 3, kPoseSize>(
                                     new AnchoredDisplacementCost{&rest, s.pose, anchor->target[j],
                                                                  s.joints[j] - anchor->source[j], j}),
                                 loss(weights.velocity_scale, weights.lambda_velocity), e);
      }
    }
    for (const Constraint& c : s.constraints)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ConstraintCost, 3, kPoseSize>(new ConstraintCost{&rest, &view, s.pose, c}),
          loss(weights.constraint_scale,
               c.kind == ConstraintKind::position_3d ? weights.lambda_3d : weights.lambda_2d),
          e);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-10;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // Ceres' cost is half the sum RetargetWindow minimises.
  return {static_cast<int>(summary.iterations.size()), 2 * summary.final_cost};
}

}  // namespace doppel::solver
