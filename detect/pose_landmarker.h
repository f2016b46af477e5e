// The BlazePose landmark model on one rotated region: cuts the 256×256 crop, runs
// pose_landmark_{lite,full,heavy}, refines the landmarks from the heatmap, and maps landmarks,
// world landmarks and mask back to the image.
#pragma once

#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/inference.h"
#include "detect/pose_result.h"

namespace doppel::detect {

struct LandmarkOutput {
  PoseResult pose;  // `present` is left false: the caller applies its presence threshold
  RotatedRoi next;  // the region for the next frame, from auxiliary landmarks 33 and 34
};

class PoseLandmarker {
 public:
  // `model` is lite, full or heavy (anything else is a UsageError).
  PoseLandmarker(Backend backend, const std::filesystem::path& models, int threads,
                 std::string_view model);
  LandmarkOutput run(const cv::Mat& bgr, const RotatedRoi& roi);

 private:
  std::unique_ptr<InferenceModel> model_;
  cv::Mat crop_, rgb_, float_, probability_, probability8_;
  std::vector<float> landmarks_;  // the model's 39 × 5 values, refined
};

}  // namespace doppel::detect
