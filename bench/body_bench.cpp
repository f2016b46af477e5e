// Body model costs per call on one core: shape evaluation, forward kinematics (double and Ceres
// Jets), skinning the 13k-vertex body, and turning a BVH frame into a pose.
// Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include <random>

#include <ceres/jet.h>

#include "body/body_model.h"
#include "body/bvh_retarget.h"
#include "body/kinematics.h"

namespace doppel::body {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::load(BodyModel::default_dir());
  return m;
}

Pose some_pose() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  Pose pose;
  for (int i = 0; i < kPoseSize; ++i) pose[i] = u(rng);
  return pose;
}

void BM_ShapeMesh(benchmark::State& state) {
  Eigen::VectorXd beta = model().shapes().defaults();
  beta[model().shapes().index("height")] = 0.8;
  for (auto _ : state) benchmark::DoNotOptimize(model().shape(beta));
}
BENCHMARK(BM_ShapeMesh)->Unit(benchmark::kMillisecond);

void BM_ShapeJointsOnly(benchmark::State& state) {
  Eigen::VectorXd beta = model().shapes().defaults();
  beta[model().shapes().index("height")] = 0.8;
  std::array<Eigen::Vector3d, kJointCount> joints;
  double stature;
  for (auto _ : state) {
    model().rest_joints(beta.data(), joints.data(), &stature);
    benchmark::DoNotOptimize(joints);
  }
}
BENCHMARK(BM_ShapeJointsOnly)->Unit(benchmark::kMicrosecond);

// What a shape fit's cost pays per evaluation and chunk of 8 parameters (fit_shape's Ceres
// dynamic autodiff stride): joints and stature with 8 derivatives.
void BM_ShapeJointsJets(benchmark::State& state) {
  using Jet = ceres::Jet<double, 8>;
  Eigen::VectorXd beta = model().shapes().defaults();
  beta[model().shapes().index("height")] = 0.8;
  std::vector<Jet> jets(beta.size());
  for (int i = 0; i < beta.size(); ++i) jets[i] = i < 8 ? Jet(beta[i], i) : Jet(beta[i]);
  std::array<Vec3<Jet>, kJointCount> joints;
  Jet stature;
  for (auto _ : state) {
    model().rest_joints(jets.data(), joints.data(), &stature);
    benchmark::DoNotOptimize(joints);
  }
}
BENCHMARK(BM_ShapeJointsJets)->Unit(benchmark::kMicrosecond);

void BM_ForwardKinematics(benchmark::State& state) {
  const ShapedBody s = model().shape();
  const Pose pose = some_pose();
  std::array<Rigid<double>, kJointCount> t;
  for (auto _ : state) {
    forward_kinematics(s.joints, pose.data(), t.data());
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_ForwardKinematicsJets(benchmark::State& state) {
  using Jet = ceres::Jet<double, kPoseSize>;
  const ShapedBody s = model().shape();
  const Pose pose = some_pose();
  std::array<Jet, kPoseSize> jets;
  for (int i = 0; i < kPoseSize; ++i) jets[i] = Jet(pose[i], i);
  std::array<Rigid<Jet>, kJointCount> t;
  for (auto _ : state) {
    forward_kinematics(s.joints, jets.data(), t.data());
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_ForwardKinematicsJets)->Unit(benchmark::kMicrosecond);

void BM_SkinBody(benchmark::State& state) {
  const ShapedBody s = model().shape();
  const Pose pose = some_pose();
  SkinTransforms<double> t;
  std::vector<Vec3<double>> out(model().mesh().surface.size());
  for (auto _ : state) {
    skin_transforms(s.joints, pose.data(), t);
    skin_vertices(model().skin(), model().mesh().surface, s.vertices, t, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["vertices"] = static_cast<double>(out.size());
}
BENCHMARK(BM_SkinBody)->Unit(benchmark::kMicrosecond);

void BM_BvhFrameToPose(benchmark::State& state) {
  static const io::Bvh bvh = io::read_bvh(BodyModel::default_dir() / ".." / "mocap" / "cmu_02_02_walk.bvh");
  const ShapedBody s = model().shape();
  const BvhRetarget retarget(bvh, s, "walk");
  int frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(retarget.pose(frame));
    frame = (frame + 1) % bvh.frame_count();
  }
}
BENCHMARK(BM_BvhFrameToPose)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace doppel::body

BENCHMARK_MAIN();
