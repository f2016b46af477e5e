#include "apps/pose_overlay.h"

#include <algorithm>
#include <array>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace doppel::apps {

namespace {

// MediaPipe's POSE_CONNECTIONS: the skeleton's bones between BlazePose landmarks.
constexpr std::array<std::pair<int, int>, 35> bones = {{
    {0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},   {9, 10},
    {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19}, {12, 14}, {14, 16},
    {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {24, 26},
    {25, 27}, {26, 28}, {27, 29}, {28, 30}, {29, 31}, {30, 32}, {27, 31}, {28, 32}}};

// Landmarks the model thinks are hidden or out of frame would draw bones through the body.
constexpr float min_visibility = 0.5f;

}  // namespace

void PoseOverlay::process(FramePacket& packet) {
  if (!packet.pose || !packet.pose->present) return;
  const PoseLandmarks& pose = *packet.pose;
  cv::Mat& image = packet.image;
  // The mask covers the landmark model's region only: blend there, which on a full-HD frame is a
  // fraction of the pixels.
  const cv::Rect region = pose.mask_area;
  if (!pose.mask.empty()) {
    // Tint the person: at most half the pixel's colour goes to the mask colour.
    cv::Mat tint_weight;
    pose.mask.convertTo(tint_weight, CV_32F, 0.5 / 255);
    cv::Mat keep_weight = 1.0 - tint_weight;
    cv::Mat tint(region.size(), image.type(), cv::Scalar(255, 0, 255));
    cv::Mat blended;
    cv::blendLinear(image(region), tint, keep_weight, tint_weight, blended);
    blended.copyTo(image(region));
  }
  // Line widths in proportion to the frame, so 480p and 4K overlays look alike.
  const int width = std::max(2, image.rows / 300);
  auto point = [&](int i) {
    return cv::Point2f(pose.landmarks[i].x, pose.landmarks[i].y);
  };
  auto visible = [&](int i) { return pose.landmarks[i].visibility >= min_visibility; };
  for (auto [a, b] : bones)
    if (visible(a) && visible(b))
      cv::line(image, point(a), point(b), cv::Scalar(255, 255, 255), width, cv::LINE_AA);
  // BlazePose numbers the left side odd and the right side even: left orange, right blue.
  for (int i = 0; i < pose_landmark_count; ++i)
    if (visible(i))
      cv::circle(image, point(i), width * 2, i % 2 ? cv::Scalar(0, 128, 255) : cv::Scalar(255, 128, 0),
                 cv::FILLED, cv::LINE_AA);
}

}  // namespace doppel::apps
