// A synthetic textured target for the texturing tests: the real body model wearing a procedural
// texture (a hue per body part under a 4 cm checker laid out on the rest surface in 3D, so that it
// runs on across UV seams), standing in the A-pose 3 m in front of a camera, turned about its
// vertical axis; rendered with the ray caster and the plain UV-texture path of ViewTexturer.
#pragma once

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "body/body_model.h"
#include "core/target_model.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"
#include "render/ray_caster.h"
#include "render/texture_baking.h"
#include "render/view_texturing.h"
#include "testing.h"

namespace doppel::testing {

inline const body::BodyModel& texturing_model() {
  static const body::BodyModel model = body::BodyModel::load(shared("assets/makehuman"));
  return model;
}

inline const Camera& texturing_camera() {
  static const Camera camera = Camera::from_fov(640, 480, 60);
  return camera;
}

// The body turned by `yaw_degrees` about its vertical axis (0 faces the camera), pelvis 3 m away
// on the optical axis, in the motion frame (solver/types.h).
inline body::Pose turned_pose(double yaw_degrees) {
  body::Pose pose = body::Pose::Zero();
  pose[1] = yaw_degrees * std::numbers::pi / 180;
  pose.tail<3>() = Eigen::Vector3d(0, -0.85, -3);
  return pose;
}

// The texture: per texel of the atlas, the colour of its rest surface point; the gutters padded.
inline cv::Mat3b synthetic_texture(const body::BodyModel& model, int size) {
  const render::UvAtlas atlas = render::UvAtlas::build(model.mesh(), size);
  const std::vector<render::BodyPart> parts = render::triangle_parts(model);
  const body::ShapedBody rest = model.shape();
  cv::Mat3b hsv(size, size, cv::Vec3b(0, 0, 0));
  cv::Mat1b filled(size, size, uchar(0));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int t = atlas.triangle(y, x);
      if (t < 0) continue;
      const auto& tri = model.mesh().triangles[t];
      const cv::Vec2f b = atlas.barycentric(y, x);
      const Eigen::Vector3d p = (1 - b[0] - b[1]) * rest.vertices[tri[0]] + b[0] * rest.vertices[tri[1]] +
                                b[1] * rest.vertices[tri[2]];
      const int cell = static_cast<int>(std::floor(p.x() / 0.04) + std::floor(p.y() / 0.04) + std::floor(p.z() / 0.04));
      const int part = static_cast<int>(parts[t]);
      hsv(y, x) = cv::Vec3b(static_cast<uchar>(part * 180 / render::kBodyPartCount), 200, (cell & 1) ? 240 : 90);
      filled(y, x) = 255;
    }
  cv::Mat3b bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  // Gutters take their nearest island's colour so that mip levels do not darken the islands' rims.
  cv::Mat1f distance;
  cv::Mat1i labels;
  cv::distanceTransform(~filled, distance, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Vec3b> by_label(size * size + 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (filled(y, x)) by_label[labels(y, x)] = bgr(y, x);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (!filled(y, x)) bgr(y, x) = by_label[labels(y, x)];
  return bgr;
}

// A target of the default shape wearing `texture`, without reference views.
inline TargetModel synthetic_target(const body::BodyModel& model, const cv::Mat3b& texture) {
  TargetModel target;
  target.name = "synthetic";
  const body::ShapedBody rest = model.shape();
  target.shape = rest.beta;
  target.stature = rest.stature;
  target.rest_vertices = rest.vertices;
  target.median_texture = texture;
  return target;
}

struct Rendered {
  cv::Mat3b image;  // composited over black
  cv::Mat1b mask;   // coverage ≥ ½
  // The layer as shaded (colour, alpha = coverage).
  cv::Mat bgra;
};

// The target posed by `pose`, ray cast and shaded by `texturer`.
inline Rendered render_view(const body::BodyModel& model, const TargetModel& target, const body::Pose& pose,
                            const render::ViewTexturer& texturer) {
  const Camera& camera = texturing_camera();
  const Eigen::Matrix3d camera_from_motion = render::view_camera_from_motion();
  const body::ShapedBody shaped = render::target_shaped_body(model, target);
  render::RayCaster caster(model.mesh().triangles, static_cast<int>(model.mesh().vertices.size()), 1);
  caster.update(render::pose_in_camera(model, shaped, pose, camera_from_motion).vertices);
  render::HitBuffer hits;
  caster.cast(camera, hits);
  Rendered out;
  out.bgra = cv::Mat(camera.height, camera.width, CV_8UC4);
  texturer.shade(hits, pose, camera_from_motion, out.bgra);
  out.image.create(camera.height, camera.width);
  out.mask.create(camera.height, camera.width);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const cv::Vec4b p = out.bgra.at<cv::Vec4b>(y, x);
      for (int k = 0; k < 3; ++k) out.image(y, x)[k] = static_cast<uchar>((p[k] * p[3] + 127) / 255);
      out.mask(y, x) = p[3] >= 128 ? 255 : 0;
    }
  return out;
}

// A reference view of the target as a photo of it would be: the render, its mask and its pose.
inline TargetView photographed(const body::BodyModel& model, const TargetModel& target, double yaw_degrees,
                               const render::ViewTexturer& truth) {
  TargetView view;
  view.source = "synthetic yaw " + std::to_string(yaw_degrees);
  const body::Pose pose = turned_pose(yaw_degrees);
  const Rendered r = render_view(model, target, pose, truth);
  view.image = r.image;
  view.mask = r.mask;
  view.camera = texturing_camera();
  view.pose = pose;
  view.yaw_degrees = yaw_degrees;
  return view;
}

}  // namespace doppel::testing
