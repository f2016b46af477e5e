// The frames of reference every folder shares, and the one turn between them.
//
// The camera frame C is DESIGN §5's (x right, y down, z forward, metres) and is the world frame.
// Body poses (body/kinematics.h) are expressed in the motion frame M = C turned 180° about x
// (x right, y up, z toward the camera): the body model is y-up, so an upright body facing the
// camera has a near-zero root rotation in M, far from the axis-angle's half-turn singularity, and
// a motion written as BVH is y-up as BVH readers expect. M and C share their origin.
#pragma once

#include <Eigen/Core>

namespace doppel {

// A point or direction of M in C; for any scalar (Ceres' Jets too). The turn is its own inverse.
template <class T>
Eigen::Matrix<T, 3, 1> camera_from_motion(const Eigen::Matrix<T, 3, 1>& p) {
  return {p.x(), -p.y(), -p.z()};
}

// The same turn as a rotation matrix.
inline Eigen::Matrix3d camera_from_motion() {
  Eigen::Matrix3d r;
  for (int k = 0; k < 3; ++k)
    r.col(k) = camera_from_motion(Eigen::Vector3d(Eigen::Vector3d::Unit(k)));
  return r;
}

}  // namespace doppel
