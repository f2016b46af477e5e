// What the solvers exchange: frames of reference, motions, feet and the floor.
//
// The frames (camera C, motion M) and the turn between them are core/frames.h's.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "body/kinematics.h"
#include "core/frames.h"

namespace doppel::solver {

// One frame of a motion; `valid` false marks a gap (no pose known there).
struct MotionFrame {
  body::Pose pose = body::Pose::Zero();
  bool valid = true;
};

struct Motion {
  double fps = 30;
  std::vector<MotionFrame> frames;
};

// The four foot points contacts are detected on, in this order everywhere.
enum FootPoint { left_heel, left_toe, right_heel, right_toe };
inline constexpr int kFootPoints = 4;
using FootPositions = std::array<Eigen::Vector3d, kFootPoints>;
using FootContacts = std::array<bool, kFootPoints>;

// A plane n·x + d = 0 with unit n pointing up, toward the body.
struct Floor {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  double offset = 0;
  double height(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

}  // namespace doppel::solver
