#include "body/body_model.h"

#include <fstream>
#include <random>

#include <ceres/jet.h>
#include <gmock/gmock.h>

#include "core/error.h"
#include "model.h"

namespace doppel::body {
namespace {

using ::testing::HasSubstr;

using doppel::testing::body_model;

Eigen::VectorXd random_shape(std::mt19937& rng, double spread = 1.0) {
  const ShapeSpace& s = body_model().shapes();
  Eigen::VectorXd beta = s.defaults();
  for (int i = 0; i < s.size(); ++i) {
    const auto& p = s.parameters()[i];
    std::uniform_real_distribution<double> u(p.fallback - spread * (p.fallback - p.min),
                                             p.fallback + spread * (p.max - p.fallback));
    beta[i] = u(rng);
  }
  return beta;
}

Pose random_pose(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-max_angle, max_angle), t(-1, 1);
  Pose pose;
  for (int i = 0; i < 3 * kJointCount; ++i) pose[i] = u(rng);
  for (int i = 0; i < 3; ++i) pose[3 * kJointCount + i] = t(rng);
  return pose;
}

std::vector<Eigen::Vector3d> skin_all(const ShapedBody& s, const Pose& pose) {
  const BodyModel& m = body_model();
  SkinTransforms<double> transforms;
  skin_transforms(s.joints, pose.data(), transforms);
  std::vector<Vec3<double>> out(m.mesh().surface.size());
  skin_vertices(m.skin(), m.mesh().surface, s.vertices, transforms, out.data());
  return out;
}

TEST(BodyModel, LoadsTheMakeHumanAssetsInMetres) {
  const BodyModel& m = body_model();
  EXPECT_EQ(m.mesh().vertices.size(), 19158u);
  EXPECT_EQ(m.mesh().surface.size(), 13380u);
  EXPECT_EQ(m.mesh().triangles.size(), 2u * 13378u);
  EXPECT_EQ(m.mesh().triangles.size(), m.mesh().triangle_uvs.size());
  EXPECT_EQ(m.rig().bones.size(), 163u);
  EXPECT_EQ(m.rig().bones[0].name, "root");
  // The base mesh (all parameters at their minimum contribute nothing only for the measures, so
  // look at the raw vertices): 16.66 dm tall.
  double lo = 1e9, hi = -1e9;
  for (int v : m.mesh().surface) {
    lo = std::min(lo, m.mesh().vertices[v].y());
    hi = std::max(hi, m.mesh().vertices[v].y());
  }
  EXPECT_NEAR(hi - lo, 1.666, 0.001);
  // Every surface vertex has weights summing to one.
  for (int v : m.mesh().surface) {
    double sum = 0;
    for (int k = m.skin().offsets[v]; k < m.skin().offsets[v + 1]; ++k) sum += m.skin().weights[k];
    ASSERT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
}

TEST(BodyModel, MalformedAssetsNameFileAndLine) {
  doppel::testing::TempDir dir;
  {
    std::ofstream(dir / "bad.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 zero\n";
    std::ofstream(dir / "bad.target") << "# comment\n12 0.1 0.2\n";
  }
  try {
    load_obj(dir / "bad.obj");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.obj:3:")) << e.what();
  }
  try {
    load_target(dir / "bad.target", 100);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.target:2:")) << e.what();
  }
  EXPECT_THROW(BodyModel::load(dir.path()), InputError);
  {
    std::ofstream(dir / "bad.mhskel") << "{\n \"bones\": {\n \"root\": [,]\n}\n}\n";
  }
  try {
    load_mhskel(dir / "bad.mhskel", 10);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.mhskel:3:")) << e.what();
  }
}

TEST(BodyModel, RestJointIsTheMeanOfItsVertexGroup) {
  std::mt19937 rng(1);
  const BodyModel& m = body_model();
  for (const Eigen::VectorXd& beta : {m.shapes().defaults(), random_shape(rng)}) {
    const ShapedBody s = m.shape(beta);
    for (size_t j = 0; j < m.rig().joints.size(); ++j) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int v : m.rig().joints[j]) mean += s.vertices[v];
      mean /= m.rig().joints[j].size();
      ASSERT_LT((s.rig_joints[j] - mean).norm(), 1e-12) << m.rig().joint_names[j];
    }
    // The driving knee is the head of the MakeHuman lower leg.
    const int knee = m.rig().bones[m.rig().bone("lowerleg01.L")].head;
    EXPECT_LT((s.joints[left_knee] - s.rig_joints[knee]).norm(), 1e-12);
    // The mesh-free path agrees with the mesh.
    std::array<Eigen::Vector3d, kJointCount> joints;
    double stature = 0;
    m.rest_joints(beta.data(), joints.data(), &stature);
    EXPECT_NEAR(stature, s.stature, 1e-9);
    for (int j = 0; j < kJointCount; ++j) EXPECT_LT((joints[j] - s.joints[j]).norm(), 1e-9) << kJointNames[j];
  }
}

TEST(BodyModel, StandsOnTheGround) {
  std::mt19937 rng(2);
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape(random_shape(rng));
  double lo = 1e9;
  for (int v : m.mesh().surface) lo = std::min(lo, s.vertices[v].y());
  EXPECT_NEAR(lo, 0.0, 1e-12);
}

TEST(BodyModel, DefaultBodyIsLeftRightSymmetric) {
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape();
  for (int j = 0; j < kJointCount; ++j) {
    Eigen::Vector3d mirrored = s.joints[kMirrorJoint[j]];
    mirrored.x() = -mirrored.x();
    EXPECT_LT((s.joints[j] - mirrored).norm(), 1e-3) << kJointNames[j];
  }
  EXPECT_GT(s.joints[left_shoulder].x(), 0.1);  // the body's left is +x
  EXPECT_GT(s.joints[left_foot].z(), s.joints[left_ankle].z() + 0.05);  // toes point to +z
}

double distance(const ShapedBody& s, int a, int b) { return (s.joints[a] - s.joints[b]).norm(); }

TEST(ShapeSpace, StatureGrowsWithHeight) {
  const BodyModel& m = body_model();
  const int h = m.shapes().index("height");
  ASSERT_GE(h, 0);
  Eigen::VectorXd beta = m.shapes().defaults();
  double previous = 0;
  for (double value = 0; value <= 1.0001; value += 0.125) {
    beta[h] = value;
    const double stature = m.shape(beta).stature;
    EXPECT_GT(stature, previous + 0.005) << "height " << value;
    previous = stature;
  }
}

TEST(ShapeSpace, MeasuresLengthenTheirBones) {
  const BodyModel& m = body_model();
  struct Case {
    const char* parameter;
    int a, b;
  };
  for (const Case& c : {Case{"upperarm_length", left_shoulder, left_elbow},
                        Case{"lowerarm_length", left_elbow, left_wrist},
                        Case{"upperleg_height", left_hip, left_knee},
                        Case{"lowerleg_height", left_knee, left_ankle},
                        Case{"shoulder_dist", left_shoulder, right_shoulder},
                        Case{"neck_height", neck, head}}) {
    const int p = m.shapes().index(c.parameter);
    ASSERT_GE(p, 0) << c.parameter;
    Eigen::VectorXd beta = m.shapes().defaults();
    double previous = 0;
    for (double value : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      beta[p] = value;
      const double length = distance(m.shape(beta), c.a, c.b);
      EXPECT_GT(length, previous) << c.parameter << " = " << value;
      previous = length;
    }
  }
}

TEST(ShapeSpace, RejectsOutOfRangeValues) {
  const BodyModel& m = body_model();
  Eigen::VectorXd beta = m.shapes().defaults();
  beta[m.shapes().index("weight")] = 1.5;
  try {
    m.shape(beta);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("weight"));
  }
}

TEST(Skinning, ZeroPoseReproducesTheRestMeshExactly) {
  std::mt19937 rng(3);
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape(random_shape(rng));
  const auto posed = skin_all(s, Pose::Zero());
  for (size_t i = 0; i < posed.size(); ++i) ASSERT_EQ(posed[i], s.vertices[m.mesh().surface[i]]) << i;
}

TEST(Kinematics, BoneLengthsArePreservedUnderAnyPose) {
  std::mt19937 rng(4);
  const ShapedBody s = body_model().shape(random_shape(rng));
  for (int trial = 0; trial < 20; ++trial) {
    const Pose pose = random_pose(rng, 3.0);
    std::array<Rigid<double>, kJointCount> world;
    forward_kinematics(s.joints, pose.data(), world.data());
    for (int j = 1; j < kJointCount; ++j) {
      const int p = kJointParents[j];
      EXPECT_NEAR((posed_joint(s.joints, world.data(), j) - posed_joint(s.joints, world.data(), p)).norm(), (s.joints[j] - s.joints[p]).norm(), 1e-12);
    }
  }
}

TEST(Kinematics, ElbowFlexionOfNinetyDegreesPutsTheWristWhereGeometrySays) {
  const ShapedBody s = body_model().shape();
  const Eigen::Vector3d upper = s.joints[left_elbow] - s.joints[left_shoulder];
  const Eigen::Vector3d fore = s.joints[left_wrist] - s.joints[left_elbow];
  // Flex about the axis normal to the arm's plane: the forearm turns by 90° within that plane.
  const Eigen::Vector3d axis = upper.cross(fore).normalized();
  Pose pose = Pose::Zero();
  pose.segment<3>(3 * left_elbow) = axis * (M_PI / 2);
  std::array<Rigid<double>, kJointCount> world;
  forward_kinematics(s.joints, pose.data(), world.data());
  const Eigen::Vector3d expected = s.joints[left_elbow] + axis.cross(fore) + axis * axis.dot(fore);
  EXPECT_LT((posed_joint(s.joints, world.data(), left_wrist) - expected).norm(), 1e-12);
  const Eigen::Vector3d posed_fore = posed_joint(s.joints, world.data(), left_wrist) - posed_joint(s.joints, world.data(), left_elbow);
  EXPECT_NEAR(posed_fore.dot(fore), 0.0, 1e-12);
  EXPECT_LT((posed_joint(s.joints, world.data(), left_elbow) - s.joints[left_elbow]).norm(), 1e-15);
  EXPECT_LT((posed_joint(s.joints, world.data(), right_wrist) - s.joints[right_wrist]).norm(), 1e-15);
  // The skin of the hand follows the wrist: the middle knuckle moves rigidly with it.
  EXPECT_NEAR((posed_joint(s.joints, world.data(), left_hand) - posed_joint(s.joints, world.data(), left_wrist)).norm(),
              (s.joints[left_hand] - s.joints[left_wrist]).norm(), 1e-12);
}

TEST(Kinematics, JetsCarryExactDerivatives) {
  using Jet = ceres::Jet<double, kPoseSize>;
  std::mt19937 rng(5);
  const ShapedBody s = body_model().shape();
  const Pose pose = random_pose(rng, 1.0);
  std::array<Jet, kPoseSize> jets;
  for (int i = 0; i < kPoseSize; ++i) jets[i] = Jet(pose[i], i);
  std::array<Rigid<Jet>, kJointCount> world_jet;
  forward_kinematics(s.joints, jets.data(), world_jet.data());
  const double h = 1e-6;
  for (int i = 0; i < kPoseSize; i += 7) {
    Pose plus = pose, minus = pose;
    plus[i] += h;
    minus[i] -= h;
    std::array<Rigid<double>, kJointCount> wp, wm;
    forward_kinematics(s.joints, plus.data(), wp.data());
    forward_kinematics(s.joints, minus.data(), wm.data());
    for (int j : {left_wrist, right_foot, head}) {
      const Eigen::Vector3d numeric = (posed_joint(s.joints, wp.data(), j) - posed_joint(s.joints, wm.data(), j)) / (2 * h);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(posed_joint(s.joints, world_jet.data(), j)[k].v[i], numeric[k], 1e-6);
    }
  }
  // At the zero pose the derivative of a rotation is the cross product with the offset.
  std::array<Jet, kPoseSize> zero;
  for (int i = 0; i < kPoseSize; ++i) zero[i] = Jet(0.0, i);
  forward_kinematics(s.joints, zero.data(), world_jet.data());
  const Eigen::Vector3d offset = s.joints[left_wrist] - s.joints[left_elbow];
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d expected = Eigen::Vector3d::Unit(k).cross(offset);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(posed_joint(s.joints, world_jet.data(), left_wrist)[c].v[3 * left_elbow + k], expected[c], 1e-12);
  }
}

}  // namespace
}  // namespace doppel::body
