// A given stature (metres) as a residual on β: the scale a single camera cannot see, which the
// landmarks and silhouettes of a target fit would otherwise leave to the shape prior.
#pragma once

#include <array>

#include <ceres/ceres.h>

#include "body/body_model.h"

namespace doppel::solver {

struct StatureCost {
  const body::BodyModel& model;
  double stature;    // metres
  double tolerance;  // metres missed at unit cost

  template <class T>
  bool operator()(const T* beta, T* residual) const {
    std::array<body::Vec3<T>, body::kJointCount> joints;
    T reached;
    model.rest_joints(beta, joints.data(), &reached);
    residual[0] = (reached - T(stature)) / T(tolerance);
    return true;
  }

  template <int ShapeSize>
  static ceres::CostFunction* create(const body::BodyModel& model, double stature, double tolerance) {
    return new ceres::AutoDiffCostFunction<StatureCost, 1, ShapeSize>(new StatureCost{model, stature, tolerance});
  }
};

}  // namespace doppel::solver
