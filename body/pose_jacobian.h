// The derivatives of posed points by the pose (body/kinematics.h), in closed form. Turning joint
// a's rotation moves every point the joint carries about the posed joint: ∂q/∂w_a,i =
// ω_a,i × (q − c_a), with c_a the posed joint and ω_a,i the axis that pose scalar turns about in the
// motion frame (the columns of the rotation's left Jacobian, carried by the parents' rotation). A
// twist bone turns about its joint with its own rotation of the same three scalars. Ceres' Jets
// through forward kinematics carry all kPoseSize derivatives through every product, most of them
// zero (a landmark hangs on a few joints): this is the same Jacobian at a fraction of the cost.
#pragma once

#include <array>

#include <Eigen/Core>

#include "body/kinematics.h"
#include "body/landmarks.h"

namespace doppel::body {

using PointJacobian = Eigen::Matrix<double, 3, kPoseSize>;

class PoseJacobian {
 public:
  PoseJacobian(const RestJoints& rest, const double* pose);

  // The pose's skinning transforms, as skin_transforms() computes them.
  const SkinTransforms<double>& transforms() const { return transforms_; }
  // Adds weight × ∂q/∂pose to `out`, for q = transforms()[influence] · x the posed place of a
  // rest point x that `influence` carries.
  void add(int influence, const Eigen::Vector3d& q, double weight, PointJacobian& out) const;

 private:
  SkinTransforms<double> transforms_;
  // Per influence: the joint whose pose scalars turn it, the joint it hangs from (-1 for the
  // root), its posed pivot, and the axes (columns) of its three scalars in the motion frame.
  std::array<int, kInfluenceCount> joint_{}, parent_{};
  std::array<Eigen::Vector3d, kInfluenceCount> pivot_;
  std::array<Eigen::Matrix3d, kInfluenceCount> axes_;
};

// ∂/∂pose of landmark_position() at the pose `jacobian` was made for.
PointJacobian landmark_jacobian(const BodyModel& model, const ShapedBody& body, const Landmark& landmark,
                                const PoseJacobian& jacobian);

}  // namespace doppel::body
