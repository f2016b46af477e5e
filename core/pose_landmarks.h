// One person's body landmarks in one frame, as the Detect stage hands them on: plain data, so
// that the packet, the file formats and the solvers need not know how they were found.
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace doppel {

inline constexpr int pose_landmark_count = 33;  // BlazePose topology (0 nose … 32 right foot)

struct PoseLandmark {
  float x = 0, y = 0;  // image pixels (continuous: the top-left corner of the image is 0, 0)
  float z = 0;         // depth relative to the hip centre, in the same pixel scale as x
  float visibility = 0, presence = 0;  // probabilities
};

struct PoseLandmarks {
  bool present = false;  // a person was found (presence ≥ the detector's threshold)
  float presence = 0;    // pose presence probability
  std::array<PoseLandmark, pose_landmark_count> landmarks{};
  // Metres, origin at the hip centre, camera axes (x right, y down, z away from the camera).
  std::array<cv::Point3f, pose_landmark_count> world{};
  // The person's probability (CV_8U, 255 = certain) over `mask_area`, the part of what the
  // landmark model saw where it is not zero; zero everywhere else. Empty when no one is in view.
  cv::Mat mask;
  cv::Rect mask_area;

  // The mask over a whole image of this size: zero outside `mask_area`.
  cv::Mat full_mask(cv::Size image) const {
    cv::Mat full = cv::Mat::zeros(image, CV_8UC1);
    if (!mask.empty()) mask.copyTo(full(mask_area));
    return full;
  }
};

}  // namespace doppel
