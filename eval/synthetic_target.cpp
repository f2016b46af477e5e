#include "eval/synthetic_target.h"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "body/landmarks.h"
#include "core/frames.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"
#include "render/compositing.h"
#include "render/hit_buffer.h"
#include "render/ray_caster.h"
#include "render/texture_baking.h"
#include "solver/landmark_body.h"
#include "solver/types.h"

namespace doppel::eval {

cv::Mat3b surface_texture(const body::BodyModel& model, const std::vector<Eigen::Vector3d>& rest_vertices, int size,
                          const SurfaceColour& colour) {
  const render::UvAtlas atlas = render::UvAtlas::build(model.mesh(), size);
  const std::vector<render::BodyPart> parts = render::triangle_parts(model);
  cv::Mat3b out(size, size, cv::Vec3b(0, 0, 0));
  cv::Mat1b filled(size, size, uchar(0));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int t = atlas.triangle(y, x);
      if (t < 0) continue;
      const auto& tri = model.mesh().triangles[t];
      const cv::Vec2f b = atlas.barycentric(y, x);
      const Eigen::Vector3d p = (1 - b[0] - b[1]) * rest_vertices[tri[0]] + b[0] * rest_vertices[tri[1]] +
                                b[1] * rest_vertices[tri[2]];
      out(y, x) = colour(p, parts[t]);
      filled(y, x) = 255;
    }
  // Gutters take their nearest island's colour so that mip levels do not darken the islands' rims.
  cv::Mat1f distance;
  cv::Mat1i labels;
  cv::distanceTransform(~filled, distance, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Vec3b> by_label(size * size + 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (filled(y, x)) by_label[labels(y, x)] = out(y, x);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (!filled(y, x)) out(y, x) = by_label[labels(y, x)];
  return out;
}

cv::Mat3b synthetic_texture(const body::BodyModel& model, int size) {
  // Painted in HSV and converted at the end: a gutter copies its island's HSV, so it gets its BGR.
  const cv::Mat3b hsv = surface_texture(model, model.shape().vertices, size, [](const Eigen::Vector3d& p, render::BodyPart part) {
    const int cell = static_cast<int>(std::floor(p.x() / 0.04) + std::floor(p.y() / 0.04) + std::floor(p.z() / 0.04));
    return cv::Vec3b(static_cast<uchar>(static_cast<int>(part) * 180 / render::kBodyPartCount), 200, (cell & 1) ? 240 : 90);
  });
  cv::Mat3b bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr;
}

TargetModel synthetic_target(const body::ShapedBody& body, const cv::Mat3b& texture) {
  TargetModel target;
  target.name = "synthetic";
  target.shape = body.beta;
  target.stature = body.stature;
  target.rest_vertices = body.vertices;
  target.median_texture = texture;
  return target;
}

body::Pose turned_pose(double yaw_degrees, double distance) {
  body::Pose pose = body::Pose::Zero();
  pose[1] = yaw_degrees * std::numbers::pi / 180;
  pose.tail<3>() = Eigen::Vector3d(0, -0.85, -distance);
  return pose;
}

body::Pose walking_in_place(double phase, double stature, const Camera& camera, double fraction) {
  const double swing = 0.5 * std::sin(phase);
  body::Pose pose = body::Pose::Zero();
  pose.segment<3>(3 * body::pelvis) = Eigen::Vector3d(0, 0.5, 0);
  pose.segment<3>(3 * body::left_hip) = Eigen::Vector3d(swing, 0, 0);
  pose.segment<3>(3 * body::right_hip) = Eigen::Vector3d(-swing, 0, 0);
  pose.segment<3>(3 * body::left_knee) = Eigen::Vector3d(0.3 + 0.3 * swing, 0, 0);
  pose.segment<3>(3 * body::right_knee) = Eigen::Vector3d(0.3 - 0.3 * swing, 0, 0);
  pose.segment<3>(3 * body::left_shoulder) = Eigen::Vector3d(-swing, 0, 0.4);
  pose.segment<3>(3 * body::right_shoulder) = Eigen::Vector3d(swing, 0, -0.4);
  pose.segment<3>(3 * body::right_elbow) = Eigen::Vector3d(0, -0.6, 0);
  const double distance = camera.fy * stature / (fraction * camera.height);
  pose.tail<3>() = Eigen::Vector3d(0, -stature / 2, -distance);
  return pose;
}

body::Pose a_pose(const body::ShapedBody& body, const Staging& staging) {
  body::Pose pose = body::Pose::Zero();
  for (int side : {0, 1}) {
    const int shoulder = side == 0 ? body::left_shoulder : body::right_shoulder;
    const int wrist = side == 0 ? body::left_wrist : body::right_wrist;
    const Eigen::Vector3d arm = body.joints[wrist] - body.joints[shoulder];
    const double elevation = std::atan2(arm.y(), std::abs(arm.x()));
    const double down = -std::numbers::pi / 4 - elevation;  // about +z: the left arm (+x) turns up for positive angles
    pose[3 * shoulder + 2] = side == 0 ? down : -down;
  }
  pose.segment<3>(0) = Eigen::Vector3d(0, staging.yaw_degrees * std::numbers::pi / 180, 0);
  const Eigen::Vector3d root = body.joints[body::pelvis];
  pose.tail<3>() = Eigen::Vector3d(-root.x(), -staging.camera_height, -staging.distance - root.z());
  return pose;
}

SyntheticPhoto render_target(const body::BodyModel& model, const TargetModel& target, const body::Pose& pose,
                             const render::ViewTexturer& texturer, const Camera& camera, int threads) {
  const Eigen::Matrix3d camera_from_motion = doppel::camera_from_motion();
  const body::ShapedBody shaped = render::target_shaped_body(model, target);
  render::RayCaster caster(model.mesh().triangles, static_cast<int>(model.mesh().vertices.size()), threads);
  caster.update(render::pose_in_camera(model, shaped, pose, camera_from_motion).vertices);
  render::HitBuffer hits;
  caster.cast(camera, hits);
  SyntheticPhoto out;
  out.bgra = cv::Mat(camera.height, camera.width, CV_8UC4);
  texturer.shade(hits, pose, camera_from_motion, out.bgra);
  cv::Mat image, mask;
  render::composite(out.bgra, cv::Mat::zeros(camera.height, camera.width, CV_8UC3), image);
  cv::extractChannel(out.bgra, mask, 3);
  cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
  out.image = image;
  out.mask = mask;
  return out;
}

TargetView photographed(const body::BodyModel& model, const TargetModel& target, double yaw_degrees,
                        const render::ViewTexturer& texturer, const Camera& camera) {
  TargetView view;
  view.source = "synthetic yaw " + std::to_string(yaw_degrees);
  const body::Pose pose = turned_pose(yaw_degrees);
  const SyntheticPhoto photo = render_target(model, target, pose, texturer, camera);
  view.image = photo.image;
  view.mask = photo.mask;
  view.camera = camera;
  view.pose = pose;
  view.yaw_degrees = yaw_degrees;
  return view;
}

PoseLandmarks noisy_landmarks(const body::BodyModel& model, const body::ShapedBody& body, const body::Pose& pose,
                              const Camera& camera, std::mt19937& rng, double pixel_sigma, double world_sigma) {
  const std::vector<body::Landmark> set = body::landmarks(model, body::LandmarkSet::blazepose33);
  const solver::LandmarkBody lb(model, set, body.beta);
  std::array<body::Vec3<double>, pose_landmark_count> p;
  lb.landmarks(pose.data(), p.data());
  std::normal_distribution<double> pixel(0, pixel_sigma), world(0, world_sigma);
  const Eigen::Matrix3d camera_from_motion = doppel::camera_from_motion();
  const Eigen::Vector3d hips = camera_from_motion * (0.5 * (p[solver::kLeftHipLandmark] + p[solver::kRightHipLandmark]));
  PoseLandmarks out;
  out.present = true;
  out.presence = 1;
  for (int i = 0; i < pose_landmark_count; ++i) {
    const Eigen::Vector3d c = camera_from_motion * p[i];
    Eigen::Vector2d uv;
    camera.project(c.data(), uv.data());
    out.landmarks[i] = {float(uv.x() + pixel(rng)), float(uv.y() + pixel(rng)), 0, 1, 1};
    const Eigen::Vector3d w = c - hips;
    out.world[i] = cv::Point3f(float(w.x() + world(rng)), float(w.y() + world(rng)), float(w.z() + world(rng)));
  }
  return out;
}

}  // namespace doppel::eval
