#include "solver/target_fit.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "solver/contour_deformation.h"
#include "solver/observation.h"
#include "solver/pose_fit.h"
#include "solver/shape_consensus.h"
#include "solver/silhouette_costs.h"
#include "solver/stature_cost.h"

namespace doppel::solver {

ShapedPoser::ShapedPoser(const body::BodyModel& model) : model_(model) {
  if (model.shapes().size() != kShapeSize)
    throw std::logic_error(fmt::format("target fit: the shape space has {} parameters, not {}",
                                       model.shapes().size(), kShapeSize));
  const body::Mesh& mesh = model.mesh();
  basis_index_.assign(mesh.vertices.size(), -1);
  std::vector<std::vector<int>> groups;
  double lo = 1e300;
  for (int v : mesh.surface) {
    basis_index_[v] = static_cast<int>(groups.size());
    groups.push_back({v});
    lo = std::min(lo, mesh.vertices[v].y());
  }
  // Landmarks may sit on helper geometry (the eyes) off the rendered surface.
  for (const body::Landmark& l : body::landmarks(model, body::LandmarkSet::blazepose33))
    for (int v : l.vertices)
      if (basis_index_[v] < 0) {
        basis_index_[v] = static_cast<int>(groups.size());
        groups.push_back({v});
      }
  // The same candidates for the soles as body::BodyModel's: no target moves a vertex more than
  // 2 cm relative to the others there.
  for (int v : mesh.surface)
    if (mesh.vertices[v].y() < lo + 0.02) bottom_.push_back(basis_index_[v]);
  for (int j = 0; j < body::kJointCount; ++j)
    for (int rj : model.binding().pivots[j]) {
      pivots_[j].push_back(static_cast<int>(groups.size()));
      groups.push_back(model.rig().joints[rj]);
    }

  // Each point's mean rest place and its offset per target that moves it (as body::PointBasis).
  const body::ShapeSpace& space = model.shapes();
  std::vector<std::vector<std::pair<int, double>>> uses(mesh.vertices.size());
  points_.resize(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int v : groups[g]) {
      sum += mesh.vertices[v];
      uses[v].emplace_back(static_cast<int>(g), 1.0 / groups[g].size());
    }
    points_[g].base = sum / groups[g].size();
  }
  for (int t = 0; t < space.target_count(); ++t) {
    const body::Target& target = space.target(t);
    for (size_t k = 0; k < target.vertices.size(); ++k)
      for (const auto& [g, share] : uses[target.vertices[k]]) {
        Point& point = points_[g];
        if (point.targets.empty() || point.targets.back() != t) {
          point.targets.push_back(t);
          point.deltas.emplace_back(Eigen::Vector3d::Zero());
        }
        point.deltas.back() += share * target.offsets[k];
      }
  }
  bottom_heights_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(bottom_.size()), space.target_count() + 1);
  for (size_t i = 0; i < bottom_.size(); ++i) {
    const Point& point = points_[bottom_[i]];
    bottom_heights_(i, space.target_count()) = point.base.y();
    for (size_t k = 0; k < point.targets.size(); ++k) bottom_heights_(i, point.targets[k]) = point.deltas[k].y();
  }
}

namespace {

using body::Pose;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The views' world landmarks turned onto the first view's by their torsos, so that the shape
// consensus, which reads differences between successive frames as noise, sees the views as
// frames of one standing body rather than of a body spinning round.
Observation aligned(const Observation& o, const Observation& reference) {
  const int torso[] = {11, 12, 23, 24};
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : torso) cov += reference.world[i] * o.world[i].transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  Observation out = o;
  for (auto& w : out.world) w = r * w;
  return out;
}

// Mask outline points, evenly spaced along the outlines, at pixel centres.
std::vector<Eigen::Vector2d> outline_points(const cv::Mat1b& mask, int count) {
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask.clone(), outlines, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  size_t total = 0;
  for (const auto& o : outlines) total += o.size();
  const double stride = std::max(1.0, double(total) / std::max(1, count));
  std::vector<Eigen::Vector2d> out;
  double next = 0, at = 0;
  for (const auto& o : outlines)
    for (const cv::Point& q : o)
      if (at++ >= next) {
        next += stride;
        out.emplace_back(q.x + 0.5, q.y + 0.5);
      }
  return out;
}

// Distance to the nearest outline pixel, in pixels.
cv::Mat1f outline_distance(const cv::Mat1b& outline) {
  cv::Mat1f d;
  cv::distanceTransform(outline == 0, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return d;
}

double reprojection_rms(const ShapedPoser& poser, const std::vector<body::Landmark>& landmarks,
                        const Eigen::VectorXd& beta, const Pose& pose, const Camera& camera, const Observation& o) {
  std::array<body::Vec3<double>, pose_landmark_count> p;
  const std::vector<int> none;
  poser.posed<double>(beta.data(), pose.data(), none, nullptr, landmarks, p.data());
  double sum = 0;
  int n = 0;
  for (int i = 0; i < pose_landmark_count; ++i)
    if (o.weight[i] > 0) {
      const Eigen::Vector3d c = ViewCost::to_camera(p[i]);
      Eigen::Vector2d uv;
      camera.project(c.data(), uv.data());
      sum += (uv - o.pixels[i]).squaredNorm();
      ++n;
    }
  return n > 0 ? std::sqrt(sum / n) : 0;
}

}  // namespace

TargetFitResult fit_target(const body::BodyModel& model, const std::vector<TargetViewInput>& views,
                           const TargetFitOptions& options, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  if (views.empty()) throw std::logic_error("target fit: no views");
  const int count = static_cast<int>(views.size());
  TargetFitResult result;
  const Clock::time_point start = Clock::now();

  std::vector<std::string> names(count);
  std::vector<Observation> observations(count);
  std::vector<SilhouetteView> silhouettes(count);
  for (int k = 0; k < count; ++k) {
    const TargetViewInput& view = views[k];
    names[k] = view.name.empty() ? fmt::format("view {}", k) : view.name;
    if (!view.landmarks.present) throw InputError(names[k] + ": no person detected");
    observations[k] = observe(view.landmarks, view.camera, options.min_visibility);
    if (observations[k].used() < 8)
      throw InputError(fmt::format("{}: only {} usable landmarks, no person to fit", names[k], observations[k].used()));
    if (view.mask.empty()) throw InputError(names[k] + ": no person mask");
    try {
      silhouettes[k] = make_silhouette_view(view.camera, view.mask, options.silhouette_height);
    } catch (const std::logic_error& e) {
      throw std::logic_error(names[k] + ": " + e.what());
    }
    if (cv::countNonZero(silhouettes[k].mask) < 100) throw InputError(names[k] + ": the person mask is empty");
  }

  ShapeConsensus consensus;
  for (int k = 0; k < count; ++k) consensus.add(aligned(observations[k], observations[0]));
  const ShapeConsensus::Estimate first_shape = consensus.estimate(model, model.shapes().defaults(), options.stature);
  const Eigen::VectorXd beta0 = first_shape.shape;
  for (Observation& o : observations)
    for (Eigen::Vector3d& p : o.world) p *= first_shape.landmark_scale;
  Eigen::VectorXd beta = beta0;
  PoseFitOptions pose_options;
  pose_options.max_iterations = 30;
  std::vector<Pose> poses(count), first(count);
  for (int k = 0; k < count; ++k) {
    PoseFitter fitter(model, views[k].camera, pose_options);
    fitter.set_shape(beta0);
    const PoseFitResult fit = fitter.fit(observations[k], nullptr);
    if (!fit.ok) throw InputError(names[k] + ": " + fit.message);
    poses[k] = first[k] = fit.pose;
  }
  result.initial_seconds = seconds_since(start);
  say(fmt::format("target fit: first shape and {} poses in {:.1f} s", count, result.initial_seconds));

  const Clock::time_point fit_start = Clock::now();
  const ShapedPoser poser(model);
  const std::vector<body::Landmark> landmarks = body::landmarks(model, body::LandmarkSet::blazepose33);
  const body::ShapeSpace& space = model.shapes();
  const int nb = space.size();
  std::vector<cv::Mat1f> distances(count);
  for (int k = 0; k < count; ++k) distances[k] = outline_distance(silhouettes[k].outline);
  std::vector<std::unique_ptr<DistanceField>> fields(count);
  for (int k = 0; k < count; ++k) fields[k] = std::make_unique<DistanceField>(distances[k]);
  std::vector<std::vector<Eigen::Vector2d>> outlines(count);
  for (int k = 0; k < count; ++k) outlines[k] = outline_points(silhouettes[k].mask, options.contour_points);

  for (int round = 0; round < options.rounds; ++round) {
    const body::ShapedBody shaped = model.shape(beta);
    ceres::Problem problem;
    problem.AddParameterBlock(beta.data(), nb);
    for (int p = 0; p < nb; ++p) {
      problem.SetParameterLowerBound(beta.data(), p, space.parameters()[p].min);
      problem.SetParameterUpperBound(beta.data(), p, space.parameters()[p].max);
    }
    for (int k = 0; k < count; ++k) {
      const SilhouetteView& sv = silhouettes[k];
      const BodySilhouette body = render_silhouette(model, shaped, poses[k], sv, options.contour_points);
      ViewCost cost{poser, landmarks, views[k].camera, observations[k],
                                options.pixel_sigma * image_extent(observations[k]), options.world_sigma,
                                sv.camera, *fields[k], {}, {}, options.silhouette_sigma_px, 0, 0};
      for (const auto& c : body.contour) cost.contour.push_back(c.vertex);
      // Mask outline points to their nearest body contour vertex; far ones are another part's.
      const double reach = 0.1 * sv.camera.height;
      for (const Eigen::Vector2d& q : outlines[k]) {
        int best = -1;
        double best_d = reach * reach;
        for (size_t c = 0; c < body.contour.size(); ++c)
          if (const double d = (body.contour[c].pixel - q).squaredNorm(); d < best_d) {
            best_d = d;
            best = static_cast<int>(c);
          }
        if (best >= 0) cost.matches.push_back({best, q});
      }
      // Each direction gets half the silhouette's weight, spread over its terms.
      const double share = options.silhouette_weight * pose_landmark_count / 2;
      cost.contour_scale = cost.contour.empty() ? 0 : std::sqrt(share / cost.contour.size());
      cost.match_scale = cost.matches.empty() ? 0 : std::sqrt(share / cost.matches.size());
      problem.AddResidualBlock(new ViewCostFunction(std::move(cost)), nullptr, beta.data(), poses[k].data());

      Eigen::VectorXd pull = Eigen::VectorXd::Constant(body::kPoseSize, options.pose_prior);
      pull.head<3>().setConstant(0.01);
      pull.tail<3>().setConstant(0.01);
      problem.AddResidualBlock(new ceres::NormalPrior(ceres::Matrix(pull.asDiagonal()), first[k]), nullptr,
                               poses[k].data());
    }
    Eigen::VectorXd shape_pull(nb);
    for (int p = 0; p < nb; ++p)
      shape_pull[p] = options.shape_prior / (space.parameters()[p].max - space.parameters()[p].min);
    problem.AddResidualBlock(new ceres::NormalPrior(ceres::Matrix(shape_pull.asDiagonal()), beta0), nullptr,
                             beta.data());
    if (!std::isnan(options.stature))
      problem.AddResidualBlock(StatureCost::create<kShapeSize>(model, options.stature, 0.002), nullptr, beta.data());

    ceres::Solver::Options solver;
    solver.max_num_iterations = options.max_iterations;
    // The poses' blocks eliminated by conjugate gradients: measured 2.5× faster than the dense
    // Schur complement here, whose time went into forming every pose block's normal equations.
    solver.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver.num_threads = 2;
    solver.function_tolerance = 1e-5;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable() || !beta.allFinite())
      throw InputError(fmt::format("target fit: the joint fit diverged in round {}", round + 1));
    say(fmt::format("target fit: round {}/{}: {} iterations, cost {:.1f} → {:.1f}", round + 1, options.rounds,
                    summary.iterations.size(), summary.initial_cost, summary.final_cost));
  }
  result.fit_seconds = seconds_since(fit_start);

  const body::ShapedBody shaped = model.shape(beta);
  for (int k = 0; k < count; ++k) {
    result.fit_iou.push_back(silhouette_iou(render_silhouette(model, shaped, poses[k], silhouettes[k], 0).mask,
                                            silhouettes[k].mask));
    result.reprojection_px.push_back(
        reprojection_rms(poser, landmarks, beta, poses[k], views[k].camera, observations[k]));
  }
  result.silhouette_iou = result.fit_iou;
  result.rest_vertices = shaped.vertices;
  result.stature = shaped.stature;

  if (options.deform) {
    const Clock::time_point deform_start = Clock::now();
    ContourDeformationOptions deform_options;
    deform_options.max_deformation_m = options.max_deformation_m;
    const ContourDeformation deformation = deform_to_contours(model, shaped, poses, silhouettes, deform_options);
    body::ShapedBody deformed = shaped;
    deformed.vertices = deformation.rest_vertices;
    double lo = 1e300, hi = -1e300;
    for (int v : model.mesh().surface) {
      lo = std::min(lo, deformed.vertices[v].y());
      hi = std::max(hi, deformed.vertices[v].y());
    }
    result.stature = hi - lo;
    for (int k = 0; k < count; ++k)
      result.silhouette_iou[k] =
          silhouette_iou(render_silhouette(model, deformed, poses[k], silhouettes[k], 0).mask, silhouettes[k].mask);
    result.rest_vertices = deformation.rest_vertices;
    result.deformation_controls = deformation.controls;
    result.deform_seconds = seconds_since(deform_start);
    say(fmt::format("target fit: deformed to {} contour points ({} rejected), at most {:.1f} cm, in {:.1f} s",
                    deformation.controls, deformation.rejected, 100 * deformation.max_displacement_m,
                    result.deform_seconds));
  }

  for (int k = 0; k < count; ++k)
    if (result.silhouette_iou[k] < 0.8)
      result.warnings.push_back(fmt::format("{}: the body covers its mask poorly (IoU {:.2f})", names[k],
                                            result.silhouette_iou[k]));
  result.shape = beta;
  result.poses = poses;
  return result;
}

}  // namespace doppel::solver
