// The inverse of the shape space: the β whose bone lengths and stature best match given ones
// (bounded least squares with a weak pull toward the start, so unconstrained directions stay put).
#pragma once

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "body/body_model.h"

namespace doppel::body {

// Distance at rest between two driving joints, or between the midpoints of two sets of them
// (shoulder to shoulder; the shoulders' midpoint to the hips').
struct JointDistance {
  std::vector<int> a, b;
  double metres = 0;
};

struct ShapeGoal {
  // bone_lengths[j]: distance from joint j to its parent (metres); NaN leaves it free. [0] unused.
  std::array<double, kJointCount> bone_lengths;
  std::vector<JointDistance> distances;
  double stature = std::numeric_limits<double>::quiet_NaN();
  ShapeGoal() { bone_lengths.fill(std::numeric_limits<double>::quiet_NaN()); }
};

// The bone lengths and stature of a shaped body.
ShapeGoal measure(const ShapedBody& body);

struct ShapeFitOptions {
  double tolerance = 0.001;  // metres a length may miss by at unit cost
  double prior = 0.01;       // cost of moving a parameter across its whole range
  int max_iterations = 100;
};

// Starts from `start` (the defaults if empty); results stay inside the parameter ranges.
Eigen::VectorXd fit_shape(const BodyModel& model, const ShapeGoal& goal, Eigen::VectorXd start = {},
                          const ShapeFitOptions& options = {});

// The β nearest `start` (the defaults if empty) whose stature is `stature` metres.
Eigen::VectorXd shape_of_stature(const BodyModel& model, double stature, Eigen::VectorXd start = {});

}  // namespace doppel::body
