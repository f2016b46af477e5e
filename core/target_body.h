// The target actor's body in one frame, as the Retarget stage hands it on: the retargeted pose on
// the target's shape, as plain vectors (body/kinematics.h, body/shape.h) like core/body_fit.h.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/target_constraint.h"

namespace doppel {

// The source frame a target pose was made from, as the Retarget stage took it (solver::SourceFrame
// as plain data): what the run's constraint figures are scored from, on the sink's side
// (eval/retarget_evaluation.h), so that the Retarget stage's thread does no scoring.
struct RetargetSource {
  bool valid = false;      // false: a gap
  Eigen::VectorXd start;   // θ^s in M: the source's rotations on the target's root path
  Eigen::VectorXd direct;  // the source's pose as it was: direct transfer
  std::vector<Eigen::Vector3d> joints;  // the source's driving joints at the target's size, M
  std::vector<Constraint> constraints;  // this frame's, positions resolved
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();  // the floor's normal in M, as far as it is known
};

struct TargetBody {
  // Pose in the motion frame (core/frames.h); empty where the source has none (lost).
  Eigen::VectorXd pose;
  Eigen::VectorXd shape;  // β_t
  int constraints = 0;    // constraints the retargeting honoured in this frame
  RetargetSource source;
};

}  // namespace doppel
