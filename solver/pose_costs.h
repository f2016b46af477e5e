// The residuals of the per-frame pose fit (solver/pose_fit.h), one functor each. Unknown: the
// body pose in the motion frame M (kPoseSize scalars).
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <ceres/jet.h>
#include <ceres/sized_cost_function.h>

#include "body/kinematics.h"
#include "body/pose_jacobian.h"
#include "core/camera.h"
#include "core/frames.h"
#include "solver/landmark_body.h"
#include "solver/observation.h"

namespace doppel::solver {

// Soft-L1 robustification folded into the residual vector itself: scaled so that its squared norm
// is ρ(s) = 2(√(1+s) − 1) of the plain one's s. Ceres' loss functions act per residual block,
// and one block must hold all landmarks here because they share one forward kinematics.
template <class T, int N>
void soft_l1(T* e) {
  using std::sqrt;
  T s(0);
  for (int i = 0; i < N; ++i) s += e[i] * e[i];
  if (!(s > T(1e-12))) return;
  const T scale = sqrt(T(2) * (sqrt(T(1) + s) - T(1)) / s);
  for (int i = 0; i < N; ++i) e[i] *= scale;
}

// Landmark i's reprojection error (2, in units of `pixel_sigma`) and the error of its hip-centred
// position against the world landmark (3, in units of `world_sigma`), from its posed place `p` and
// the hip centre `hips` in the motion frame, weighted by the landmark's visibility and robustified.
template <class T>
void landmark_residual(int i, const body::Vec3<T>& p, const body::Vec3<T>& hips, const Camera& camera,
                       const Observation& observation, double pixel_sigma, double world_sigma, T* r) {
  const double w = observation.weight[i];
  if (w <= 0) {
    for (int k = 0; k < 5; ++k) r[k] = T(0);
    return;
  }
  const T sw(std::sqrt(w));
  // A point at or behind the camera is pulled forward rather than projected through the
  // singularity.
  const body::Vec3<T> c = camera_from_motion(p);
  const T z = c.z() > T(0.05) ? c.z() : T(0.05);
  const T cz[3] = {c.x(), c.y(), z};
  T uv[2];
  camera.project(cz, uv);
  r[0] = sw * (uv[0] - T(observation.pixels[i].x())) / T(pixel_sigma);
  r[1] = sw * (uv[1] - T(observation.pixels[i].y())) / T(pixel_sigma);
  soft_l1<T, 2>(r);
  const body::Vec3<T> d =
      camera_from_motion(body::Vec3<T>(p - hips));  // the world landmarks' axes are C's
  const Eigen::Vector3d& o = observation.world[i];
  for (int k = 0; k < 3; ++k) r[2 + k] = sw * (d[k] - T(o[k])) / T(world_sigma);
  soft_l1<T, 3>(r + 2);
}

template <class T>
body::Vec3<T> hip_centre(const std::array<body::Vec3<T>, pose_landmark_count>& p) {
  return T(0.5) * (p[kLeftHipLandmark] + p[kRightHipLandmark]);
}

// Every landmark's residuals (5 each, in landmark order) from `p`, the posed landmarks.
template <class T>
void landmark_residuals(const std::array<body::Vec3<T>, pose_landmark_count>& p, const Camera& camera,
                        const Observation& observation, double pixel_sigma, double world_sigma, T* residuals) {
  const body::Vec3<T> hips = hip_centre(p);
  for (int i = 0; i < pose_landmark_count; ++i)
    landmark_residual(i, p[i], hips, camera, observation, pixel_sigma, world_sigma, residuals + 5 * i);
}

// The landmark residuals of a pose of a body of fixed shape.
struct LandmarkCost {
  static constexpr int kResiduals = 5 * pose_landmark_count;

  const LandmarkBody& body;
  const Camera& camera;
  const Observation& observation;
  double pixel_sigma, world_sigma;

  template <class T>
  bool operator()(const T* pose, T* residuals) const {
    std::array<body::Vec3<T>, pose_landmark_count> p;
    body.landmarks(pose, p.data());
    landmark_residuals(p, camera, observation, pixel_sigma, world_sigma, residuals);
    return true;
  }
};

// LandmarkCost as a Ceres cost over the pose, its Jacobian in closed form: the landmarks' by the
// pose from body/pose_jacobian.h, each landmark's residuals by its place and the hip centre (six
// scalars) through a short Jet, joined by the chain rule. The same derivatives as
// AutoDiffCostFunction<LandmarkCost> (tests/solver/pose_fit_test.cpp), at a fraction of the cost.
class LandmarkCostFunction : public ceres::SizedCostFunction<LandmarkCost::kResiduals, body::kPoseSize> {
 public:
  explicit LandmarkCostFunction(LandmarkCost cost) : cost_(cost) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr || jacobians[0] == nullptr) return cost_(parameters[0], residuals);
    std::array<body::Vec3<double>, pose_landmark_count> p;
    std::array<body::PointJacobian, pose_landmark_count> dp;
    cost_.body.landmarks(parameters[0], p.data(), dp.data());
    const body::Vec3<double> hips = hip_centre(p);
    const body::PointJacobian dhips = 0.5 * (dp[kLeftHipLandmark] + dp[kRightHipLandmark]);
    using Jet = ceres::Jet<double, 6>;
    body::Vec3<Jet> pj, hj;
    for (int k = 0; k < 3; ++k) hj[k] = Jet(hips[k], 3 + k);
    Eigen::Map<Eigen::Matrix<double, LandmarkCost::kResiduals, body::kPoseSize, Eigen::RowMajor>> jacobian(jacobians[0]);
    for (int i = 0; i < pose_landmark_count; ++i) {
      for (int k = 0; k < 3; ++k) pj[k] = Jet(p[i][k], k);
      Jet r[5];
      landmark_residual(i, pj, hj, cost_.camera, cost_.observation, cost_.pixel_sigma, cost_.world_sigma, r);
      for (int k = 0; k < 5; ++k) {
        residuals[5 * i + k] = r[k].a;
        jacobian.row(5 * i + k) = r[k].v.head<3>().transpose() * dp[i] + r[k].v.tail<3>().transpose() * dhips;
      }
    }
    return true;
  }

 private:
  LandmarkCost cost_;
};

// Knees and elbows are hinges: bending the wrong way, or about any other axis than the hinge
// (the forearm may still twist), costs. The hinge axis turns the bone toward `bend` (back for
// the shin, forward for the forearm) and is found from the rest bone of each shape.
struct HingeCost {
  static constexpr int kResiduals = 3 * 4;
  struct Hinge {
    int joint;
    Eigen::Vector3d axis, bone, other;  // orthonormal: flexion axis, bone direction, the third
    double twist_weight;
  };
  std::array<Hinge, 4> hinges;
  double weight;

  template <class T>
  bool operator()(const T* pose, T* residuals) const {
    for (int h = 0; h < 4; ++h) {
      const Hinge& g = hinges[h];
      const T* w = pose + 3 * g.joint;
      auto along = [&](const Eigen::Vector3d& a) { return w[0] * T(a.x()) + w[1] * T(a.y()) + w[2] * T(a.z()); };
      const T flexion = along(g.axis);
      residuals[3 * h] = T(weight) * (flexion < T(0) ? flexion : T(0));
      residuals[3 * h + 1] = T(weight * g.twist_weight) * along(g.bone);
      residuals[3 * h + 2] = T(weight) * along(g.other);
    }
    return true;
  }
};

}  // namespace doppel::solver
