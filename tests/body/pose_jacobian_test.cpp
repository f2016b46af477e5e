// The closed-form pose Jacobian of the landmarks against Ceres' Jets through the same forward
// kinematics and skinning (automatic differentiation: exact to rounding, the known truth).
#include <random>

#include <ceres/jet.h>

#include "body/landmarks.h"
#include "body/pose_jacobian.h"
#include "model.h"

namespace doppel::body {
namespace {

using doppel::testing::body_model;
using Jet = ceres::Jet<double, kPoseSize>;

// Largest difference between the closed form and the Jets over every landmark of `set`.
double worst_difference(const ShapedBody& shaped, const Pose& pose, LandmarkSet set) {
  const BodyModel& m = body_model();
  std::array<Jet, kPoseSize> q;
  for (int k = 0; k < kPoseSize; ++k) q[k] = Jet(pose[k], k);
  SkinTransforms<Jet> jets;
  skin_transforms(shaped.joints, q.data(), jets);
  const PoseJacobian closed(shaped.joints, pose.data());
  double worst = 0;
  for (const Landmark& l : landmarks(m, set)) {
    const Vec3<Jet> p = landmark_position(m, shaped, l, jets);
    const PointJacobian j = landmark_jacobian(m, shaped, l, closed);
    for (int r = 0; r < 3; ++r) worst = std::max(worst, (j.row(r).transpose() - p[r].v).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(PoseJacobian, MatchesAutomaticDifferentiationAtTheRestPose) {
  const ShapedBody shaped = body_model().shape(body_model().shapes().defaults());
  EXPECT_LT(worst_difference(shaped, Pose::Zero(), LandmarkSet::blazepose33), 1e-12);
}

// Random poses up to 1.5 rad per joint (twist bones turned too), on two shapes, every landmark
// set: joints and skinned vertices alike.
TEST(PoseJacobian, MatchesAutomaticDifferentiationAtRandomPoses) {
  const BodyModel& m = body_model();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5), shift(-1, 1), share(0.1, 0.9);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::VectorXd b = m.shapes().defaults();
    if (trial % 2)
      for (int i = 0; i < b.size(); ++i) {
        const ShapeParameter& p = m.shapes().parameters()[i];
        b[i] = p.min + share(rng) * (p.max - p.min);
      }
    const ShapedBody shaped = m.shape(b);
    Pose pose;
    for (int k = 0; k < 3 * kJointCount; ++k) pose[k] = angle(rng) / (trial < 3 ? 3 : 1);
    for (int k = 3 * kJointCount; k < kPoseSize; ++k) pose[k] = shift(rng);
    for (LandmarkSet set : {LandmarkSet::blazepose33, LandmarkSet::coco17, LandmarkSet::body25})
      EXPECT_LT(worst_difference(shaped, pose, set), 1e-9) << "trial " << trial;
  }
}

// Below the tiny angle where Rodrigues' formula switches to its first-order form.
TEST(PoseJacobian, MatchesAutomaticDifferentiationAtTinyAngles) {
  const ShapedBody shaped = body_model().shape(body_model().shapes().defaults());
  Pose pose = Pose::Constant(1e-9);
  EXPECT_LT(worst_difference(shaped, pose, LandmarkSet::blazepose33), 1e-9);
}

}  // namespace
}  // namespace doppel::body
