#include "body/pose_jacobian.h"

#include <ceres/jet.h>

namespace doppel::body {
namespace {

using Jet3 = ceres::Jet<double, 3>;

// The axes a local rotation's three scalars turn about, in the rotation's parent frame: for
// each i, the vector of the skew matrix ∂R/∂w_i · Rᵀ (a turn δ about axis ω moves R to
// (I + δ[ω]×) R).
Eigen::Matrix3d local_axes(const Mat3<Jet3>& r) {
  Eigen::Matrix3d value;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) value(row, col) = r(row, col).a;
  Eigen::Matrix3d axes;
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix3d d;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) d(row, col) = r(row, col).v[i];
    const Eigen::Matrix3d m = d * value.transpose();
    axes.col(i) = 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
  }
  return axes;
}

}  // namespace

PoseJacobian::PoseJacobian(const RestJoints& rest, const double* pose) {
  skin_transforms(rest, pose, transforms_);
  std::array<Jet3, kPoseSize> turning;
  for (int k = 0; k < kPoseSize; ++k) turning[k] = Jet3(pose[k]);
  const auto parent_rotation = [&](int parent) {
    return parent < 0 ? Eigen::Matrix3d::Identity() : transforms_[parent].rotation;
  };
  for (int n = 0; n < kInfluenceCount; ++n) {
    const bool twist = n >= kJointCount;
    const int j = twist ? kTwistJoints[n - kJointCount] : n;
    for (int i = 0; i < 3; ++i) turning[3 * j + i] = Jet3(pose[3 * j + i], i);
    const Mat3<Jet3> local = twist ? twist_bone_rotation(rest, turning.data(), n - kJointCount)
                                   : axis_angle_matrix(turning.data() + 3 * j);
    for (int i = 0; i < 3; ++i) turning[3 * j + i] = Jet3(pose[3 * j + i]);
    joint_[n] = j;
    parent_[n] = kJointParents[j];
    axes_[n] = parent_rotation(parent_[n]) * local_axes(local);
    // A joint's own rotation and its twist bone's both keep the rest joint in place.
    pivot_[n] = transforms_[n] * rest[j];
  }
}

void PoseJacobian::add(int influence, const Eigen::Vector3d& q, double weight, PointJacobian& out) const {
  for (int n = influence; n >= 0; n = parent_[n]) {
    const Eigen::Vector3d arm = weight * (q - pivot_[n]);
    for (int i = 0; i < 3; ++i) out.col(3 * joint_[n] + i) += axes_[n].col(i).cross(arm);
  }
  out.rightCols<3>().diagonal().array() += weight;
}

PointJacobian landmark_jacobian(const BodyModel& model, const ShapedBody& body, const Landmark& landmark,
                                const PoseJacobian& jacobian) {
  PointJacobian out = PointJacobian::Zero();
  const double share = 1.0 / static_cast<double>(landmark.joints.size() + landmark.vertices.size());
  const SkinTransforms<double>& transforms = jacobian.transforms();
  for (int j : landmark.joints) jacobian.add(j, posed_joint(body.joints, transforms.data(), j), share, out);
  const SkinBinding& skin = model.skin();
  for (int v : landmark.vertices)
    for (int k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k) {
      const int influence = skin.influences[k];
      jacobian.add(influence, transforms[influence] * body.vertices[v], share * skin.weights[k], out);
    }
  return out;
}

}  // namespace doppel::body
