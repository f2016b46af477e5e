#include "solver/pose_fit.h"

#include <cmath>

#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <fmt/format.h>

#include "solver/pose_costs.h"
#include "solver/types.h"

namespace doppel::solver {
namespace {

using namespace body;

// How strongly each joint is pulled toward its rest rotation, per radian. Joints the landmarks
// pin down (hips, knees, shoulders, elbows) are nearly free; those they barely see (collars,
// the spine's split between its three joints, fingers) follow the prior.
constexpr std::array<double, kJointCount> kRestPull = {
    0.0,                 // pelvis: the root is free
    0.1, 0.1, 0.8,       // hips, spine1
    0.1, 0.1, 0.8,       // knees, spine2
    0.3, 0.3, 0.8,       // ankles, spine3
    1.0, 1.0, 0.5,       // toes, neck
    2.0, 2.0, 0.3,       // collars, head
    0.1, 0.1, 0.1, 0.1,  // shoulders, elbows
    0.3, 0.3, 2.0, 2.0,  // wrists, hands
};

constexpr double kTemporalTranslation = 3.0;  // per metre, relative to the per-radian pull

HingeCost make_hinges(const ShapedBody& s, double weight) {
  HingeCost cost{{}, weight};
  int h = 0;
  for (int j : {left_knee, right_knee, left_elbow, right_elbow}) {
    const bool knee = j == left_knee || j == right_knee;
    const Eigen::Vector3d bone = (s.joints[bone_child(j)] - s.joints[j]).normalized();
    const Eigen::Vector3d bend(0, 0, knee ? -1 : 1);
    const Eigen::Vector3d axis = bone.cross(bend).normalized();
    // The forearm twists freely (pronation); a shin barely does.
    cost.hinges[h++] = {j, axis, bone, axis.cross(bone), knee ? 1.0 : 0.1};
  }
  return cost;
}

ceres::CostFunction* diagonal_prior(const Pose& centre, const Eigen::VectorXd& weights) {
  const ceres::Matrix a = weights.asDiagonal();
  return new ceres::NormalPrior(a, centre);
}

}  // namespace

double image_extent(const Observation& o) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int i = 0; i < pose_landmark_count; ++i)
    if (o.weight[i] > 0) {
      lo = lo.cwiseMin(o.pixels[i]);
      hi = hi.cwiseMax(o.pixels[i]);
    }
  return std::max(1.0, (hi - lo).norm());
}

PoseFitter::PoseFitter(const BodyModel& model, const Camera& camera, const PoseFitOptions& options)
    : model_(model), camera_(camera), options_(options), landmarks_(landmarks(model, LandmarkSet::blazepose33)) {
  set_shape(model.shapes().defaults());
}

PoseFitter::~PoseFitter() = default;

void PoseFitter::set_shape(const Eigen::VectorXd& beta) { body_ = std::make_unique<LandmarkBody>(model_, landmarks_, beta); }

void PoseFitter::set_shape(body::ShapedBody shaped) {
  body_ = std::make_unique<LandmarkBody>(model_, landmarks_, std::move(shaped));
}

bool PoseFitter::initial_pose(const Observation& o, Pose& pose) const {
  const int torso[] = {11, 12, 23, 24};
  for (int i : torso)
    if (o.weight[i] <= 0) return false;
  pose = Pose::Zero();
  std::array<Vec3<double>, pose_landmark_count> rest;
  body_->landmarks(pose.data(), rest.data());
  // Kabsch on the torso: rest landmarks (M) onto the world landmarks turned into M.
  Eigen::Matrix3Xd a(3, 4), b(3, 4);
  for (int k = 0; k < 4; ++k) {
    a.col(k) = rest[torso[k]];
    b.col(k) = camera_from_motion() * o.world[torso[k]];
  }
  const Eigen::Vector3d ca = a.rowwise().mean(), cb = b.rowwise().mean();
  a.colwise() -= ca;
  b.colwise() -= cb;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(b * a.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  const Eigen::AngleAxisd aa(r);
  pose.segment<3>(0) = aa.axis() * aa.angle();
  // Distance: metric spread of the landmarks across the image plane over their pixel spread.
  Eigen::Vector2d mw = Eigen::Vector2d::Zero(), mp = Eigen::Vector2d::Zero();
  double n = 0;
  for (int i = 0; i < pose_landmark_count; ++i)
    if (o.weight[i] > 0) {
      mw += o.world[i].head<2>();
      mp += o.pixels[i];
      n += 1;
    }
  mw /= n;
  mp /= n;
  double sw = 0, sp = 0;
  for (int i = 0; i < pose_landmark_count; ++i)
    if (o.weight[i] > 0) {
      sw += (o.world[i].head<2>() - mw).squaredNorm();
      sp += (o.pixels[i] - mp).squaredNorm();
    }
  if (sp <= 0 || sw <= 0) return false;
  const double z = std::sqrt(camera_.fx * camera_.fy) * std::sqrt(sw / sp);
  const Eigen::Vector2d hips_px = 0.5 * (o.pixels[kLeftHipLandmark] + o.pixels[kRightHipLandmark]);
  const Eigen::Vector3d hips_camera((hips_px.x() - camera_.cx) * z / camera_.fx, (hips_px.y() - camera_.cy) * z / camera_.fy, z);
  const Eigen::Vector3d root = body_->shaped().joints[pelvis];
  const Eigen::Vector3d hips_rest = 0.5 * (rest[kLeftHipLandmark] + rest[kRightHipLandmark]);
  const Eigen::Vector3d hips_turned = r * (hips_rest - root) + root;
  pose.tail<3>() = camera_from_motion() * hips_camera - hips_turned;
  return true;
}

PoseFitResult PoseFitter::fit(const Observation& o, const Pose* previous) const {
  PoseFitResult result;
  if (o.used() < options_.min_landmarks) {
    result.message = fmt::format("{} usable landmarks, {} needed", o.used(), options_.min_landmarks);
    return result;
  }
  Pose x;
  if (previous) {
    x = *previous;
  } else if (!initial_pose(o, x)) {
    result.message = "shoulders and hips not all visible: cannot start a fit";
    return result;
  }
  const double extent = image_extent(o);
  const double pixel_sigma = options_.pixel_sigma * extent;

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(
      new LandmarkCostFunction(LandmarkCost{*body_, camera_, o, pixel_sigma, options_.world_sigma}), nullptr,
      x.data());
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HingeCost, HingeCost::kResiduals, kPoseSize>(
                               new HingeCost(make_hinges(body_->shaped(), 3.0 * options_.prior_weight))),
                           nullptr, x.data());
  Eigen::VectorXd rest_pull = Eigen::VectorXd::Zero(kPoseSize);
  for (int j = 0; j < kJointCount; ++j) rest_pull.segment<3>(3 * j).setConstant(kRestPull[j] * options_.prior_weight);
  problem.AddResidualBlock(diagonal_prior(Pose::Zero(), rest_pull), nullptr, x.data());
  if (previous) {
    Eigen::VectorXd near = Eigen::VectorXd::Constant(kPoseSize, options_.temporal_weight);
    near.tail<3>().setConstant(options_.temporal_weight * kTemporalTranslation);
    problem.AddResidualBlock(diagonal_prior(*previous, near), nullptr, x.data());
  }

  ceres::Solver::Options solver;
  solver.max_num_iterations = options_.max_iterations;
  solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 75 unknowns: JᵀJ is small
  solver.num_threads = 1;
  solver.function_tolerance = 1e-4;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size());

  std::array<Vec3<double>, pose_landmark_count> p;
  body_->landmarks(x.data(), p.data());
  double sum = 0, n = 0;
  for (int i = 0; i < pose_landmark_count; ++i)
    if (o.weight[i] > 0) {
      const Eigen::Vector3d c = camera_from_motion() * p[i];
      if (c.z() <= 0) continue;
      double uv[2];
      camera_.project(c.data(), uv);
      sum += (Eigen::Vector2d(uv[0], uv[1]) - o.pixels[i]).squaredNorm();
      n += 1;
    }
  result.rms_px = n > 0 ? std::sqrt(sum / n) : INFINITY;
  result.pose = x;
  if (!summary.IsSolutionUsable() || !x.allFinite()) {
    result.message = "the solver diverged";
  } else if (n < options_.min_landmarks || !(result.rms_px < 0.25 * extent)) {
    result.message = fmt::format("no pose explains the landmarks (reprojection {:.0f} px)", result.rms_px);
  } else {
    result.ok = true;
  }
  return result;
}

}  // namespace doppel::solver
