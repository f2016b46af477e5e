// The target fit on synthetic views of a known body in an A-pose: landmarks projected from the
// body with noise, masks rendered from its mesh, the body turned in front of one camera.
#include "solver/target_fit.h"

#include <algorithm>
#include <cstdio>
#include <random>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../body/model.h"
#include "body/landmarks.h"
#include "body/mesh_export.h"
#include "body/raster.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "eval/synthetic_target.h"
#include "retarget_scene.h"
#include "solver/contour_deformation.h"
#include "solver/motion_smoothing.h"
#include "solver/silhouette_costs.h"
#include "solver/types.h"

namespace doppel::solver {
namespace {

using ::testing::HasSubstr;

using doppel::testing::body_model;

constexpr double kDistance = 3.2, kCameraHeight = 1.0;

struct Scene {
  body::ShapedBody body;
  std::vector<body::Pose> poses;  // per view, its motion frame
  std::vector<TargetViewInput> views;
};

cv::Mat1b render_mask(const body::BodyModel& m, const body::ShapedBody& s, const body::Pose& pose, const Camera& camera) {
  std::vector<Eigen::Vector3d> v = body::pose_mesh(m, s, pose);
  body::TriangleRaster raster(cv::Rect(0, 0, camera.width, camera.height));
  auto screen = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d c = camera_from_motion() * p;
    Eigen::Vector2d uv;
    camera.project(c.data(), uv.data());
    return Eigen::Vector3d(uv.x(), uv.y(), 1 / c.z());
  };
  for (size_t t = 0; t < m.mesh().triangles.size(); ++t) {
    const auto& tri = m.mesh().triangles[t];
    raster.draw(screen(v[tri[0]]), screen(v[tri[1]]), screen(v[tri[2]]), static_cast<int>(t));
  }
  return raster.ids() >= 0;
}

Scene make_scene(const std::string& shape, const std::vector<double>& yaws) {
  const body::BodyModel& m = body_model();
  Scene scene;
  scene.body = m.shape(body::parse_shape(m.shapes(), shape));
  const Camera camera = Camera::from_fov(1280, 720, 60);
  std::mt19937 rng(7);
  for (double yaw : yaws) {
    const body::Pose pose = eval::a_pose(scene.body, {.distance = kDistance, .camera_height = kCameraHeight, .yaw_degrees = yaw});
    scene.poses.push_back(pose);
    TargetViewInput view{camera, eval::noisy_landmarks(m, scene.body, pose, camera, rng),
                         render_mask(m, scene.body, pose, camera), fmt::format("yaw {}", yaw)};
    scene.views.push_back(std::move(view));
  }
  return scene;
}

// Mean over views of the root-relative joint error, and of the pelvis' own error, metres.
std::pair<double, double> joint_errors(const body::ShapedBody& truth, const std::vector<body::Pose>& true_poses,
                                       const body::ShapedBody& fitted, const std::vector<body::Pose>& poses) {
  double relative = 0, root = 0;
  for (size_t k = 0; k < poses.size(); ++k) {
    const JointPositions a = joint_positions(fitted.joints, poses[k]), b = joint_positions(truth.joints, true_poses[k]);
    for (int j = 0; j < body::kJointCount; ++j)
      relative += ((a[j] - a[body::pelvis]) - (b[j] - b[body::pelvis])).norm() / (body::kJointCount * poses.size());
    root += (a[body::pelvis] - b[body::pelvis]).norm() / poses.size();
  }
  return {relative, root};
}

// `joint_tolerance`: one view leaves the depth of the limbs to the priors.
void check_fit(const Scene& scene, const TargetFitResult& r, const char* label, double joint_tolerance) {
  const body::BodyModel& m = body_model();
  const body::ShapedBody fitted = m.shape(r.shape);
  const auto [relative, root] = joint_errors(scene.body, scene.poses, fitted, r.poses);
  double worst_iou = 1, worst_fit_iou = 1;
  for (size_t k = 0; k < r.poses.size(); ++k) {
    worst_iou = std::min(worst_iou, r.silhouette_iou[k]);
    worst_fit_iou = std::min(worst_fit_iou, r.fit_iou[k]);
  }
  std::printf("%s: stature %.3f m (truth %.3f, error %.1f cm, shape's %.3f); IoU worst %.3f after the fit, %.3f after the "
              "deformation; joints %.1f cm root-relative, pelvis %.1f cm; %d controls; %.1f + %.1f + %.1f s\n",
              label, r.stature, scene.body.stature, 100 * (r.stature - scene.body.stature), fitted.stature, worst_fit_iou,
              worst_iou, 100 * relative, 100 * root, r.deformation_controls, r.initial_seconds, r.fit_seconds,
              r.deform_seconds);
  EXPECT_NEAR(r.stature, scene.body.stature, 0.02);
  for (size_t k = 0; k < r.poses.size(); ++k) {
    EXPECT_GE(r.silhouette_iou[k], 0.9) << "view " << k;
    EXPECT_LT(r.reprojection_px[k], 6) << "view " << k;
  }
  EXPECT_LT(relative, joint_tolerance);
  EXPECT_LT(root, 0.15);
}

// The fit's posed body against the model's own shaping and skinning, and its derivatives against
// central differences. The twist joints stay at rest: their twist axes follow β, which the fit's
// derivatives (as the full Jets before them) leave out.
TEST(TargetFit, ShapedPoserMatchesTheModelAndItsDerivatives) {
  const body::BodyModel& m = body_model();
  const body::ShapeSpace& space = m.shapes();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  Eigen::VectorXd beta = space.defaults();
  // Away from the memberships' kinks (0.5 for macros, 0 for measures), inside the ranges.
  for (int p = 0; p < space.size(); ++p) {
    const auto& range = space.parameters()[p];
    const double step = (0.05 + 0.1 * unit(rng)) * (range.max - range.min);
    beta[p] = std::clamp(beta[p] + (unit(rng) < 0.5 ? -step : step), range.min + 0.01, range.max - 0.01);
  }
  body::Pose pose = body::Pose::Zero();
  std::normal_distribution<double> angle(0, 0.3);
  for (int j = 0; j < body::kJointCount; ++j)
    if (std::find(body::kTwistJoints.begin(), body::kTwistJoints.end(), j) == body::kTwistJoints.end())
      for (int k = 0; k < 3; ++k) pose[3 * j + k] = angle(rng);
  pose.tail<3>() = Eigen::Vector3d(0.1, -1.0, -3.0);

  const ShapedPoser poser(m);
  const std::vector<body::Landmark> landmarks = body::landmarks(m, body::LandmarkSet::blazepose33);
  std::vector<int> vertices;
  for (size_t i = 0; i < m.mesh().surface.size(); i += 97) vertices.push_back(m.mesh().surface[i]);
  const int nv = static_cast<int>(vertices.size()), np = nv + pose_landmark_count;
  auto evaluate = [&](const Eigen::VectorXd& b, const body::Pose& q) {
    std::vector<body::Vec3<double>> out(np);
    poser.posed(b.data(), q.data(), vertices, out.data(), landmarks, out.data() + nv);
    return out;
  };

  const std::vector<Eigen::Vector3d> mesh = body::pose_mesh(m, m.shape(beta), pose);
  const std::vector<body::Vec3<double>> value = evaluate(beta, pose);
  double value_error = 0;
  for (int i = 0; i < nv; ++i) value_error = std::max(value_error, (value[i] - mesh[vertices[i]]).norm());

  std::vector<body::Vec3<Dual>> dual(np);
  poser.posed(beta.data(), pose.data(), vertices, dual.data(), landmarks, dual.data() + nv);
  double error[2] = {0, 0}, scale[2] = {0, 0};  // by β, by the pose
  constexpr double h = 1e-6;
  for (int c = 0; c < kShapeSize + body::kPoseSize; ++c) {
    Eigen::VectorXd b0 = beta, b1 = beta;
    body::Pose q0 = pose, q1 = pose;
    if (c < kShapeSize) {
      b0[c] -= h;
      b1[c] += h;
    } else {
      q0[c - kShapeSize] -= h;
      q1[c - kShapeSize] += h;
    }
    const int side = c < kShapeSize ? 0 : 1;
    const auto lo = evaluate(b0, q0), hi = evaluate(b1, q1);
    for (int i = 0; i < np; ++i)
      for (int k = 0; k < 3; ++k) {
        const double numeric = (hi[i][k] - lo[i][k]) / (2 * h);
        error[side] = std::max(error[side], std::abs(numeric - dual[i][k].v[c]));
        scale[side] = std::max(scale[side], std::abs(numeric));
      }
  }
  double dual_value_error = 0;
  for (int i = 0; i < np; ++i)
    for (int k = 0; k < 3; ++k) dual_value_error = std::max(dual_value_error, std::abs(dual[i][k].a - value[i][k]));
  std::printf("posed body: %d vertices, %.1e m from the model's mesh; derivative errors %.1e (β, largest %.2f), "
              "%.1e (pose, largest %.2f)\n",
              nv, value_error, error[0], scale[0], error[1], scale[1]);
  EXPECT_LT(value_error, 1e-9);
  EXPECT_LT(dual_value_error, 1e-12);
  EXPECT_GT(scale[0], 0.01);
  EXPECT_LT(error[0], 1e-6 * std::max(1.0, scale[0]));
  EXPECT_LT(error[1], 1e-6 * std::max(1.0, scale[1]));
}

TEST(TargetFit, EightViewsRecoverShapeAndPoses) {
  const Scene scene = make_scene(testing::kShortShape, {0, 45, 90, 135, 180, 225, 270, 315});
  const TargetFitResult r = fit_target(body_model(), scene.views);
  check_fit(scene, r, "8 views", 0.03);
}

TEST(TargetFit, OneFrontViewRecoversStature) {
  const Scene scene = make_scene(testing::kTallShape, {0});
  const TargetFitResult r = fit_target(body_model(), scene.views);
  check_fit(scene, r, "1 view", 0.06);
}

// BlazePose's world landmarks are of a body of about average size whoever is in view: here a
// tall body's are shrunk to 1.70 m. A given stature puts the scale back; the views' landmarks and
// mask then place the body at its true distance.
TEST(TargetFit, AGivenStatureSetsTheScale) {
  Scene scene = make_scene(testing::kTallShape, {0});
  const float shrink = static_cast<float>(1.70 / scene.body.stature);
  for (TargetViewInput& view : scene.views)
    for (cv::Point3f& p : view.landmarks.world) p *= shrink;
  TargetFitOptions options;
  options.stature = scene.body.stature;
  const TargetFitResult r = fit_target(body_model(), scene.views, options);
  check_fit(scene, r, "1 view, average-sized world landmarks, stature given", 0.06);
}

// A mask grown on the image's left side only, as a bulky jacket would: the deformation of the
// true body pushes that side's contour out by about the growth and leaves the rest in place.
TEST(TargetFit, DeformationFollowsAGrownSide) {
  const body::BodyModel& m = body_model();
  const Scene scene = make_scene(testing::kShortShape, {0});
  const TargetViewInput& view = scene.views[0];
  constexpr int kGrowth = 8;  // pixels of the 720-row view
  cv::Mat1b grown;
  cv::dilate(view.mask, grown, cv::getStructuringElement(cv::MORPH_RECT, {2 * kGrowth + 1, 1}));
  const int centre = static_cast<int>(std::lround(view.camera.cx));
  cv::Mat1b jacket = view.mask.clone();
  grown.colRange(0, centre).copyTo(jacket.colRange(0, centre));

  const SilhouetteView sv = make_silhouette_view(view.camera, jacket, 256);
  const ContourDeformation d = deform_to_contours(m, scene.body, scene.poses, {sv});
  body::ShapedBody deformed = scene.body;
  deformed.vertices = d.rest_vertices;

  // Displacements seen in the image, from the true rest body's projection, in 720-row pixels.
  const BodySilhouette before = render_silhouette(m, scene.body, scene.poses[0], sv, 400);
  const std::vector<Eigen::Vector3d> a = body::pose_mesh(m, scene.body, scene.poses[0]);
  const std::vector<Eigen::Vector3d> b = body::pose_mesh(m, deformed, scene.poses[0]);
  auto shift = [&](int v) {
    const Eigen::Vector3d ca = camera_from_motion() * a[v], cb = camera_from_motion() * b[v];
    Eigen::Vector2d ua, ub;
    view.camera.project(ca.data(), ua.data());
    view.camera.project(cb.data(), ub.data());
    return Eigen::Vector2d(ub - ua);
  };
  // The outer outline's sideways-facing vertices: the left ones should move left by kGrowth.
  double left = 0, right = 0;
  int nl = 0, nr = 0;
  for (const auto& c : before.contour) {
    if (std::abs(c.normal.x()) < 0.9) continue;
    const double full_u = c.pixel.x() * view.camera.width / sv.camera.width;
    const bool outer = c.normal.x() < 0 ? full_u < centre : full_u > centre;
    if (!outer) continue;
    if (c.normal.x() < 0 && full_u < centre - 40) {
      left += -shift(c.vertex).x();
      ++nl;
    } else if (c.normal.x() > 0 && full_u > centre + 40) {
      right += std::abs(shift(c.vertex).x());
      ++nr;
    }
  }
  ASSERT_GT(nl, 10);
  ASSERT_GT(nr, 10);
  left /= nl;
  right /= nr;
  // Vertices facing the camera near the middle of the body: far from every control.
  double middle = 0;
  int nm = 0;
  const JointPositions joints = joint_positions(scene.body.joints, scene.poses[0]);
  const Eigen::Vector3d spine = camera_from_motion() * joints[body::spine2];
  Eigen::Vector2d chest;
  view.camera.project(spine.data(), chest.data());
  for (int v : m.mesh().surface) {
    const Eigen::Vector3d c = camera_from_motion() * a[v];
    Eigen::Vector2d uv;
    view.camera.project(c.data(), uv.data());
    if (std::abs(uv.x() - centre) < 15 && std::abs(uv.y() - chest.y()) < 60 && c.z() < kDistance) {
      middle = std::max(middle, (d.rest_vertices[v] - scene.body.vertices[v]).norm());
      ++nm;
    }
  }
  const double iou_before = silhouette_iou(before.mask, sv.mask);
  const double iou_after = silhouette_iou(render_silhouette(m, deformed, scene.poses[0], sv, 0).mask, sv.mask);
  std::printf("grown side: %.1f px out (grown by %d), other side %.1f px, middle at most %.1f mm (%d vertices); "
              "IoU %.3f -> %.3f; %d controls, %d rejected, at most %.1f cm\n",
              left, kGrowth, right, 1000 * middle, nm, iou_before, iou_after, d.controls, d.rejected,
              100 * d.max_displacement_m);
  EXPECT_NEAR(left, kGrowth, 0.35 * kGrowth);
  EXPECT_LT(right, 1.0);
  EXPECT_LT(middle, 0.01);
  EXPECT_GT(iou_after, iou_before + 0.01);
  EXPECT_LE(d.max_displacement_m, 0.05 + 1e-9);
}

TEST(TargetFit, AViewWithoutAPersonIsNamed) {
  Scene scene = make_scene(testing::kShortShape, {0, 180});
  scene.views[1].landmarks.present = false;
  try {
    fit_target(body_model(), scene.views);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("yaw 180")) << e.what();
  }
  scene.views[1] = scene.views[0];
  scene.views[1].name = "empty.jpg";
  scene.views[1].mask = scene.views[0].mask.clone();
  scene.views[1].mask.setTo(0);
  try {
    fit_target(body_model(), scene.views);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("empty.jpg")) << e.what();
  }
}

}  // namespace
}  // namespace doppel::solver
