// Where a point of the target must be in one frame: what the retargeting honours (solver/) and
// what the packet carries for the run's constraint figures (core/target_body.h, eval/).
// Positions are in the motion frame M (core/frames.h) unless they say pixels.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace doppel {

// A point carried rigidly by a driving joint of the target: the joint itself, or a surface point
// (a heel, a toe tip), given at its place on the target's rest body.
struct Effector {
  int joint = 0;
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  std::string name;  // for reports: the joint's or the landmark's name
};

enum class ConstraintKind { position_3d, image_2d };

// Where constraints come from; reports give each its own row.
enum ConstraintGroup : int { feet_3d, file_3d, file_2d };
inline constexpr std::array<const char*, 3> kConstraintGroupNames = {"feet_3d", "file_3d",
                                                                     "file_2d"};

// Where an effector must be in one frame.
struct Constraint {
  Effector effector;
  ConstraintKind kind = ConstraintKind::position_3d;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // 3D: in M
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     // 2D: ideal pinhole pixels
  int group = feet_3d;
};

}  // namespace doppel
