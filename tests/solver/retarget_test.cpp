#include <gtest/gtest.h>

#include <random>

#include <Eigen/Cholesky>

#include "retarget_scene.h"
#include "solver/block_tridiagonal.h"
#include "solver/user_constraints.h"

namespace doppel::testing {
namespace {

using solver::SourceFrame;

TEST(BlockTridiagonal, SolvesLikeADenseCholesky) {
  const int blocks = 5, size = 4, n = blocks * size;
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  // A = JᵀJ + I for a J that ties each block only to its neighbour: block-tridiagonal and SPD.
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = std::max(0, (r / size - 1) * size); c < std::min(n, (r / size + 1) * size); ++c) j(r, c) = g(rng);
  const Eigen::MatrixXd a = j.transpose() * j + Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = g(rng);

  solver::BlockTridiagonal system;
  system.reset(blocks, size);
  for (int k = 0; k < blocks; ++k) {
    system.diagonal(k) = a.block(k * size, k * size, size, size);
    if (k + 1 < blocks) system.upper(k) = a.block(k * size, (k + 1) * size, size, size);
    system.rhs(k) = b.segment(k * size, size);
  }
  for (double damping : {0.0, 0.5}) {
    Eigen::MatrixXd damped = a;
    damped.diagonal() *= 1 + damping;
    const Eigen::VectorXd expected = damped.llt().solve(b);
    std::vector<Eigen::VectorXd> x;
    ASSERT_TRUE(system.solve(damping, x));
    for (int k = 0; k < blocks; ++k)
      EXPECT_LT((x[k] - expected.segment(k * size, size)).norm(), 1e-10) << "block " << k << " damping " << damping;
  }
  system.diagonal(2)(1, 1) = -100;  // no longer positive definite
  std::vector<Eigen::VectorXd> x;
  EXPECT_FALSE(system.solve(0, x));
}

const RetargetScene& walk() {
  static const RetargetScene s = retarget_scene("cmu_02_02_walk", kTallShape, kShortShape);
  return s;
}

TEST(RetargetWindow, DirectTransferIsTheMinimumWhenTheBodiesAreTheSame) {
  // Target = source and every constraint where the source's point is: all residuals vanish at
  // e = 0, so the solve must stay there.
  RetargetScene s = retarget_scene("cmu_02_02_walk", kTallShape, kTallShape, 20);
  std::vector<const SourceFrame*> frames;
  for (SourceFrame& f : s.frames) {
    for (Constraint& c : f.constraints) c.position = solver::effector_position(s.target.joints, c.effector, f.pose);
    frames.push_back(&f);
  }
  solver::RetargetWindow window(s.target.joints, s.view, {});
  std::vector<body::Pose> e(frames.size(), body::Pose::Zero());
  const auto stats = window.solve(frames, e, std::nullopt, {10, 1e-12, {}});
  EXPECT_LT(stats.final_cost, 1e-12);
  for (const body::Pose& x : e) EXPECT_LT(x.norm(), 1e-6);
}

TEST(FootEffectors, CarryTheFootLandmarksRigidly) {
  // The solver moves a foot point with one joint; the body moves the landmark's vertex by its skin
  // weights. Over the walk they must agree to a few millimetres.
  const RetargetScene& s = walk();
  const solver::FootPoints truth(body_model(), s.target);
  double worst = 0;
  for (const auto& f : s.motion.frames) {
    const solver::FootPositions p = truth.positions(f.pose);
    for (int i = 0; i < solver::kFootPoints; ++i)
      worst = std::max(worst, (solver::effector_position(s.target.joints, s.feet[i], f.pose) - p[i]).norm());
  }
  EXPECT_LT(worst, 0.005);
}

TEST(FootPins, HoldStillOnTheFloorAtTheTargetsOwnFootLength) {
  const RetargetScene& s = walk();
  const solver::FootPoints target_points(body_model(), s.target);
  int pinned_frames = 0, both = 0;
  std::array<std::optional<Eigen::Vector3d>, solver::kFootPoints> held;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    std::array<std::optional<Eigen::Vector3d>, solver::kFootPoints> now;
    for (const Constraint& c : s.frames[k].constraints) {
      int i = 0;
      while (s.feet[i].name != c.effector.name) ++i;
      now[i] = c.position;
      EXPECT_TRUE(s.contacts[k][i]) << "frame " << k;
      // On the floor at the height the target's point has standing flat.
      EXPECT_NEAR(s.floor.height(c.position), target_points.rest_heights()[i], 1e-9);
      if (held[i]) {
        EXPECT_EQ(*held[i], c.position) << "a pin moved during its contact, frame " << k;
      }
      ++pinned_frames;
    }
    for (int foot = 0; foot < 2; ++foot)
      if (now[2 * foot] && now[2 * foot + 1] && !(held[2 * foot] && held[2 * foot + 1])) {
        // Pinned together: the target's own heel → toe distance along the floor.
        const Eigen::Vector3d d = *now[2 * foot + 1] - *now[2 * foot];
        const Eigen::Vector3d rest = s.feet[2 * foot + 1].rest - s.feet[2 * foot].rest;
        const Eigen::Vector3d& n = s.floor.normal;
        EXPECT_NEAR((d - n.dot(d) * n).norm(), Eigen::Vector2d(rest.x(), rest.z()).norm(), 1e-9);
        ++both;
      }
    held = now;
  }
  EXPECT_GT(pinned_frames, 60);
  EXPECT_GT(both, 0);
}

TEST(Retargeter, EmitsEveryFrameInOrderAfterItsLookahead) {
  const RetargetScene& s = walk();
  solver::RetargetOptions o;
  o.lookahead = 5;
  solver::Retargeter r(s.target.joints, s.view, 30, o);
  std::vector<solver::RetargetedFrame> out;
  for (size_t k = 0; k < 30; ++k) {
    SourceFrame f = s.frames[k];
    if (k == 12 || k == 13) f.valid = false;  // a gap
    const auto emitted = r.push(f);
    EXPECT_EQ(emitted.has_value(), k >= 5) << "frame " << k;
    if (emitted) out.push_back(*emitted);
  }
  for (auto& f : r.finish()) out.push_back(f);
  ASSERT_EQ(out.size(), 30u);
  for (size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].target.valid, k != 12 && k != 13) << k;
    if (out[k].target.valid) {
      EXPECT_LT((out[k].target.pose - out[k].correction - s.frames[k].pose).norm(), 1e-12) << k;
    }
  }
}

TEST(Retargeter, RejectsALookaheadLongerThanTheWindow) {
  const RetargetScene& s = walk();
  solver::RetargetOptions o;
  o.lookahead = 60;  // the 2 s window at 30 fps holds 60 frames
  EXPECT_THROW(solver::Retargeter(s.target.joints, s.view, 30, o), std::invalid_argument);
  o.lookahead = -1;
  EXPECT_THROW(solver::Retargeter(s.target.joints, s.view, 30, o), std::invalid_argument);
  o.lookahead = 59;
  EXPECT_NO_THROW(solver::Retargeter(s.target.joints, s.view, 30, o));
}

TEST(UserConstraints, ResolveSourcePositionsPerFrame) {
  const RetargetScene& s = walk();
  const std::vector<solver::UserConstraint> given = {
      {body::left_wrist, 10, 12, ConstraintKind::position_3d, std::nullopt, std::nullopt},
      {body::right_hand, 11, 11, ConstraintKind::image_2d, std::nullopt, std::nullopt},
      {body::head, 12, 20, ConstraintKind::position_3d, Eigen::Vector3d(1, 2, 3), std::nullopt}};
  EXPECT_TRUE(solver::user_constraints_at(given, 9, s.target.joints, s.source_joints[9], s.view).empty());
  const auto at11 = solver::user_constraints_at(given, 11, s.target.joints, s.source_joints[11], s.view);
  ASSERT_EQ(at11.size(), 2u);
  EXPECT_EQ(at11[0].position, s.source_joints[11][body::left_wrist]);
  EXPECT_EQ(at11[0].group, file_3d);
  EXPECT_EQ(at11[0].effector.rest, s.target.joints[body::left_wrist]);
  const Eigen::Vector3d c = s.view.camera_from_motion * s.source_joints[11][body::right_hand];
  EXPECT_NEAR(at11[1].pixel.x(), s.view.camera.fx * c.x() / c.z() + s.view.camera.cx, 1e-9);
  EXPECT_EQ(at11[1].group, file_2d);
  const auto at12 = solver::user_constraints_at(given, 12, s.target.joints, s.source_joints[12], s.view);
  ASSERT_EQ(at12.size(), 2u);
  EXPECT_EQ(at12[1].position, Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace doppel::testing
