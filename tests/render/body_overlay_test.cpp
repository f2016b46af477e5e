#include "render/body_overlay.h"
#include "core/frames.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "testing.h"

namespace doppel::render {
namespace {

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(doppel::testing::shared("assets/makehuman"));
  return m;
}

// camera_from_motion(): the motion frame is the camera frame turned 180° about x.
const Eigen::Matrix3d kCameraFromMotion = camera_from_motion();

const Camera kCamera = Camera::from_fov(640, 480, 60);

// The rest body, its pelvis moved by `shift` in the motion frame (y up, z toward the camera).
CameraBody body_at(const Eigen::Vector3d& shift) {
  static const body::ShapedBody shape = model().shape();
  body::Pose pose = body::Pose::Zero();
  pose.tail<3>() = shift;
  return pose_in_camera(model(), shape, pose, kCameraFromMotion);
}

// Standing 3 m in front of the camera, its middle on the optical axis.
CameraBody in_view() { return body_at({0, -0.85, -3}); }

cv::Mat drawn(const CameraBody& b, const OverlayStyle& style = {}) {
  cv::Mat frame(kCamera.height, kCamera.width, CV_8UC3, cv::Scalar::all(0));
  draw_body(frame, kCamera, model().mesh(), b, style);
  return frame;
}

cv::Mat1b covered(const cv::Mat& frame) {
  cv::Mat1b mask;
  cv::cvtColor(frame, mask, cv::COLOR_BGR2GRAY);
  return mask > 0;
}

cv::Point2d projected(const Eigen::Vector3d& p) {
  cv::Point2d uv;
  kCamera.project(p.data(), &uv.x);
  return uv;
}

TEST(BodyOverlay, ShadedSilhouetteIsTheProjectedMesh) {
  const CameraBody b = in_view();
  const cv::Mat1b mask = covered(drawn(b));
  // Truth drawn independently: every projected render face filled by OpenCV.
  cv::Mat1b truth(mask.size(), 0);
  for (const auto& tri : model().mesh().triangles) {
    std::vector<cv::Point> corners;
    for (int v : tri) {
      const cv::Point2d uv = projected(b.vertices[v]);
      // OpenCV puts pixel centres at integers; 4 fractional bits.
      corners.emplace_back(cvRound((uv.x - 0.5) * 16), cvRound((uv.y - 0.5) * 16));
    }
    cv::fillConvexPoly(truth, corners, 255, cv::LINE_8, 4);
  }
  // They differ only along the outline, where OpenCV fills every pixel an edge touches and the
  // raster those whose centres lie inside.
  EXPECT_GT(cv::countNonZero(truth), 5000);
  cv::Mat1b inside, around;
  cv::erode(truth, inside, cv::Mat());
  cv::dilate(truth, around, cv::Mat());
  EXPECT_EQ(cv::countNonZero(inside & ~mask), 0);
  EXPECT_EQ(cv::countNonZero(mask & ~around), 0);
  EXPECT_GT(cv::countNonZero(mask), 0.9 * cv::countNonZero(truth));
  // Its bounding box is the projected vertices'.
  cv::Point2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int v : model().mesh().surface) {
    const cv::Point2d uv = projected(b.vertices[v]);
    lo = {std::min(lo.x, uv.x), std::min(lo.y, uv.y)};
    hi = {std::max(hi.x, uv.x), std::max(hi.y, uv.y)};
  }
  const cv::Rect box = cv::boundingRect(mask);
  EXPECT_NEAR(box.x, lo.x, 1);
  EXPECT_NEAR(box.y, lo.y, 1);
  EXPECT_NEAR(box.x + box.width, hi.x, 1);
  EXPECT_NEAR(box.y + box.height, hi.y, 1);
  // Every joint lies inside the body, so inside its silhouette.
  for (int j = 0; j < body::kJointCount; ++j) {
    const cv::Point2d uv = projected(b.joints[j]);
    EXPECT_EQ(mask(static_cast<int>(uv.y), static_cast<int>(uv.x)), 255) << body::kJointNames[j];
  }
}

TEST(BodyOverlay, BlendsOverTheFrameAndLeavesTheRestAlone) {
  cv::Mat frame(kCamera.height, kCamera.width, CV_8UC3);
  cv::randu(frame, 0, 256);
  const cv::Mat before = frame.clone();
  const CameraBody b = in_view();
  for (OverlayMode mode : {OverlayMode::shaded, OverlayMode::wireframe, OverlayMode::skeleton}) {
    OverlayStyle style;
    style.mode = mode;
    style.colour = cv::Scalar(0, 255, 0);
    style.opacity = 0.5;
    cv::Mat1b mask = covered(drawn(b, style));
    // Antialiased lines fade out where, on black, they round to nothing.
    if (mode == OverlayMode::skeleton) cv::dilate(mask, mask, cv::Mat());
    cv::Mat out = before.clone();
    draw_body(out, kCamera, model().mesh(), b, style);
    cv::Mat diff;
    cv::absdiff(out, before, diff);
    cv::Mat1b changed;
    cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero((changed > 0) & ~mask), 0) << static_cast<int>(mode);
    EXPECT_GT(cv::countNonZero(changed > 0), 1000) << static_cast<int>(mode);
  }
  // Half the body's colour and half the frame's: on black, green only, at most half of 255.
  OverlayStyle style;
  style.colour = cv::Scalar(0, 255, 0);
  style.opacity = 0.5;
  const cv::Mat on_black = drawn(b, style);
  std::vector<cv::Mat> channels;
  cv::split(on_black, channels);
  double low = 0, high = 0;
  cv::minMaxLoc(channels[1], &low, &high, nullptr, nullptr, covered(on_black));
  EXPECT_LE(high, 128);
  EXPECT_GE(low, 37);  // the darkest shade is 0.3: 0.5 · 0.3 · 255
  EXPECT_EQ(cv::countNonZero(channels[0]) + cv::countNonZero(channels[2]), 0);
}

TEST(BodyOverlay, WireframeDrawsVisibleEdgesInsideTheSilhouette) {
  const CameraBody b = in_view();
  const cv::Mat1b silhouette = covered(drawn(b));
  OverlayStyle style;
  style.mode = OverlayMode::wireframe;
  const cv::Mat1b edges = covered(drawn(b, style));
  EXPECT_EQ(cv::countNonZero(edges & ~silhouette), 0);
  // The outline is drawn, and the inside is mostly edges at this size but not all.
  cv::Mat1b inner;
  cv::erode(silhouette, inner, cv::getStructuringElement(cv::MORPH_CROSS, {3, 3}));
  EXPECT_EQ(cv::countNonZero(silhouette & ~inner & ~edges), 0);
  EXPECT_LT(cv::countNonZero(edges), cv::countNonZero(silhouette));
  EXPECT_GT(cv::countNonZero(edges & inner), 0);
}

TEST(BodyOverlay, SkeletonDrawsEveryJoint) {
  const CameraBody b = in_view();
  OverlayStyle style;
  style.mode = OverlayMode::skeleton;
  const cv::Mat1b mask = covered(drawn(b, style));
  for (int j = 0; j < body::kJointCount; ++j) {
    const cv::Point2d uv = projected(b.joints[j]);
    EXPECT_EQ(mask(static_cast<int>(uv.y), static_cast<int>(uv.x)), 255) << body::kJointNames[j];
  }
}

TEST(BodyOverlay, BodyBehindTheCameraDrawsNothing) {
  const CameraBody b = body_at({0, -0.85, 3});
  for (OverlayMode mode : {OverlayMode::shaded, OverlayMode::wireframe, OverlayMode::skeleton}) {
    OverlayStyle style;
    style.mode = mode;
    EXPECT_EQ(cv::countNonZero(covered(drawn(b, style))), 0) << static_cast<int>(mode);
  }
}

TEST(BodyOverlay, ClipsBodiesAroundAndBesideTheCamera) {
  for (const Eigen::Vector3d& shift : {Eigen::Vector3d(0, -0.85, 0),        // the camera inside the pelvis
                                       Eigen::Vector3d(0, -0.85, -0.051),   // the pelvis at the near plane
                                       Eigen::Vector3d(0, -1.5, -0.3),      // the face a hand's width away
                                       Eigen::Vector3d(1.15, -0.85, -2)})   // half out on the right
    for (OverlayMode mode : {OverlayMode::shaded, OverlayMode::wireframe, OverlayMode::skeleton}) {
      OverlayStyle style;
      style.mode = mode;
      const cv::Mat1b mask = covered(drawn(body_at(shift), style));
      // The skeleton may lie wholly behind the near plane when the camera is inside the body.
      if (mode != OverlayMode::skeleton || shift.z() < -0.2) {
        EXPECT_GT(cv::countNonZero(mask), 0) << shift.transpose() << " mode " << static_cast<int>(mode);
      }
    }
  // Half out of the image: what remains reaches the image's edge.
  const cv::Rect box = cv::boundingRect(covered(drawn(body_at({1.15, -0.85, -2}))));
  EXPECT_EQ(box.x + box.width, kCamera.width);
  EXPECT_GT(box.x, kCamera.width / 2);
}

TEST(BodyOverlay, RejectsAFrameOfAnotherSizeAndABadStyle) {
  cv::Mat frame(100, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(draw_body(frame, kCamera, model().mesh(), in_view()), std::logic_error);
  cv::Mat grey(kCamera.height, kCamera.width, CV_8UC1, cv::Scalar::all(0));
  EXPECT_THROW(draw_body(grey, kCamera, model().mesh(), in_view()), std::logic_error);
  cv::Mat right(kCamera.height, kCamera.width, CV_8UC3, cv::Scalar::all(0));
  OverlayStyle style;
  style.opacity = 1.5;
  EXPECT_THROW(draw_body(right, kCamera, model().mesh(), in_view(), style), std::logic_error);
}

}  // namespace
}  // namespace doppel::render
