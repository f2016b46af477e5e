// What the retargeting problem (DESIGN §4 step 4) is made of. Everything is in the motion frame M
// (solver/types.h) unless it says pixels.
//
// Per frame k the unknown is e_k (kPoseSize values: a correction per joint rotation, axis-angle
// added to the source's, and a root-translation offset), and the target's pose is θ_k^s + e_k on
// the target's rest skeleton. The cost is
//   Σ_k ‖W₁ e_k‖²                                              (corrections, heavier near the root)
// + λ₁ Σ_k Σ_j ρ(‖ΔP_j^t(k) − ΔP_j^s(k)‖²)                      (joint displacements k−1 → k)
// + λ₂ Σ 3D constraints ρ(‖p − P*‖²) + λ₃ Σ 2D constraints ρ(‖(x/z − u*) z‖²)
// with ρ Ceres' soft-L1 per joint or constraint, ρ(s) = 2c²(√(1 + s/c²) − 1): quadratic below
// c, the paper's L1 above it (c set apart for displacements and constraints). 2D residuals are measured in metres at the point's depth so that
// λ₃ weighs them like the 3D ones.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "body/kinematics.h"
#include "core/camera.h"
#include "core/frames.h"
#include "core/target_constraint.h"

namespace doppel::solver {

// The camera 2D constraints are seen through: intrinsics and where the camera is in M.
struct RetargetView {
  Camera camera;
  Eigen::Isometry3d camera_from_motion = Eigen::Isometry3d::Identity();
};

// A run's view: its source camera, with M sharing the camera's origin (core/frames.h).
inline RetargetView run_view(const Camera& camera) {
  RetargetView view;
  view.camera = camera;
  view.camera_from_motion.linear() = camera_from_motion();
  return view;
}

// Defaults: the paper's λ; the rest chosen on CMU walks, jumps, kicks and boxing between builds of
// 1.88 m and 1.52 m (tests/solver/retarget_evaluation_test.cpp). W₁ trades how firmly constraints
// far from the source's motion are met against how far a constraint's pull reaches in time (a
// lookahead must see it coming): at 0.012 a hand 34 cm off the motion is met to 5 mm, and a
// lookahead of one second follows the whole-sequence solve to 5 mm.
struct RetargetWeights {
  double lambda_velocity = 5;       // λ₁ (paper)
  double lambda_3d = 1;             // λ₂ (paper)
  double lambda_2d = 1;             // λ₃ (paper)
  double velocity_scale = 0.0002;   // c of the displacement terms, m per frame: nearly the paper's L1
  double constraint_scale = 0.05;   // c of the constraints, m
  double correction = 0.012;        // W₁ at the extremities, per radian
  double root_factor = 4;           // W₁ grows linearly with nearness to the root, to this × at the pelvis
  double root_translation = 0.3;    // W₁ on the root offset, per metre
};

struct SolveOptions {
  int max_iterations = 3;          // Levenberg–Marquardt iterations per solve
  double function_tolerance = 1e-6;  // stop when the cost falls by less than this fraction
  std::function<void(int iteration, double cost)> progress;  // after each iteration, if set
};

// One frame of the source as the retargeter takes it (solver/source_mapping.h makes the first
// three from the source's own).
struct SourceFrame {
  bool valid = true;                        // false: a gap, passed through as one
  body::Pose pose = body::Pose::Zero();     // θ^s in M: the source's rotations on the target's root path
  std::array<Eigen::Vector3d, body::kJointCount> joints;  // the source's joints at the target's size
  std::vector<Constraint> constraints;      // this frame's, positions resolved
  body::Pose direct = body::Pose::Zero();   // the source's pose as it was: direct transfer, for reports
};

}  // namespace doppel::solver
