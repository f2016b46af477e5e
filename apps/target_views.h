// The frames `doppel build-target` chooses its reference views from: every frame of every input
// (photos, folders of photos, videos) with the person detected in it, kept only while it is the
// best candidate of its direction around the body's vertical axis, so a long turn-around clip
// costs no more memory than the views it yields.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/pose_landmarks.h"
#include "detect/pose_tracker.h"

namespace doppel::apps {

struct TargetFrame {
  std::string source;        // file, and "#frame" for a video
  cv::Mat image;             // BGR
  PoseLandmarks landmarks;   // with the person mask
  double yaw_degrees = 0;    // the body's turn from facing the camera, from the world landmarks
  double score = 0;          // how well the person is seen (presence × visible landmarks)
};

// Reads `inputs` in order and keeps, for each of `views` equal sectors of yaw, the best-seen frame.
// Frames with no person are skipped (and counted in `skipped`); InputError when an input cannot be
// read. Progress lines go to `progress`.
std::vector<TargetFrame> choose_target_frames(const std::vector<std::string>& inputs, int views,
                                              detect::PoseTracker& tracker, int& skipped,
                                              const std::function<void(const std::string&)>& progress);

// The body's turn about its vertical axis seen from the camera, 0 when facing it, from BlazePose's
// world landmarks (the shoulders' and hips' left-to-right direction); NaN when they are not seen.
double landmark_yaw_degrees(const PoseLandmarks& landmarks);

}  // namespace doppel::apps
