#include "body/shape_fit.h"

#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "core/error.h"

namespace doppel::body {
namespace {

struct LengthCost {
  const BodyModel& model;
  ShapeGoal goal;
  double tolerance;

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    std::array<Vec3<T>, kJointCount> joints;
    T stature;
    model.rest_joints(parameters[0], joints.data(), &stature);
    int r = 0;
    for (int j = 1; j < kJointCount; ++j)
      if (!std::isnan(goal.bone_lengths[j]))
        residuals[r++] = ((joints[j] - joints[kJointParents[j]]).norm() - T(goal.bone_lengths[j])) / T(tolerance);
    auto mid = [&](const std::vector<int>& set) {
      Vec3<T> sum = Vec3<T>::Zero();
      for (int j : set) sum += joints[j];
      return Vec3<T>(sum / T(static_cast<double>(set.size())));
    };
    for (const JointDistance& d : goal.distances)
      residuals[r++] = ((mid(d.a) - mid(d.b)).norm() - T(d.metres)) / T(tolerance);
    if (!std::isnan(goal.stature)) residuals[r++] = (stature - T(goal.stature)) / T(tolerance);
    return true;
  }
};

struct PriorCost {
  Eigen::VectorXd start, scale;

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    for (int i = 0; i < start.size(); ++i) residuals[i] = (parameters[0][i] - T(start[i])) * T(scale[i]);
    return true;
  }
};

}  // namespace

ShapeGoal measure(const ShapedBody& body) {
  ShapeGoal goal;
  for (int j = 1; j < kJointCount; ++j) goal.bone_lengths[j] = (body.joints[j] - body.joints[kJointParents[j]]).norm();
  goal.stature = body.stature;
  return goal;
}

Eigen::VectorXd fit_shape(const BodyModel& model, const ShapeGoal& goal, Eigen::VectorXd start,
                          const ShapeFitOptions& options) {
  const ShapeSpace& space = model.shapes();
  if (start.size() == 0) start = space.defaults();
  space.check(start);
  Eigen::VectorXd beta = start;
  const int n = space.size();

  int residuals = (std::isnan(goal.stature) ? 0 : 1) + static_cast<int>(goal.distances.size());
  for (int j = 1; j < kJointCount; ++j) residuals += std::isnan(goal.bone_lengths[j]) ? 0 : 1;
  ceres::Problem problem;
  if (residuals > 0) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<LengthCost, 8>(new LengthCost{model, goal, options.tolerance});
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(residuals);
    problem.AddResidualBlock(cost, nullptr, beta.data());
  }
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale[i] = std::sqrt(options.prior) / (space.parameters()[i].max - space.parameters()[i].min);
  auto* prior = new ceres::DynamicAutoDiffCostFunction<PriorCost, 8>(new PriorCost{start, scale});
  prior->AddParameterBlock(n);
  prior->SetNumResiduals(n);
  problem.AddResidualBlock(prior, nullptr, beta.data());
  for (int i = 0; i < n; ++i) {
    problem.SetParameterLowerBound(beta.data(), i, space.parameters()[i].min);
    problem.SetParameterUpperBound(beta.data(), i, space.parameters()[i].max);
  }
  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  return beta;
}

Eigen::VectorXd shape_of_stature(const BodyModel& model, double stature, Eigen::VectorXd start) {
  ShapeGoal goal;
  goal.stature = stature;
  const Eigen::VectorXd beta = fit_shape(model, goal, std::move(start));
  if (const double reached = model.shape(beta).stature; std::abs(reached - stature) > 0.01)
    throw UsageError(fmt::format("a stature of {:.2f} m is beyond the body model's shape space (the nearest it reaches "
                                 "is {:.2f} m)",
                                 stature, reached));
  return beta;
}

}  // namespace doppel::body
