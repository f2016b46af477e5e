// LPIPS and FVD through networks the user supplies as ONNX files: no package here ships their
// weights, so doppel only runs them. Each model is adapted to the runner's one fixed-shape input
// (detect/inference.h) before it is loaded.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "detect/inference.h"

namespace doppel::apps {

// An LPIPS network: two inputs of 1×3×H×W (RGB, NCHW, values in [−1, 1], the official `lpips`
// convention; the first takes the prediction) and one output whose single value is the distance.
// A fixed H×W makes frames be resized to it; dynamic ones take the frames' size.
class LpipsModel {
 public:
  // Throws InputError naming `path` when it is missing, not ONNX or of another signature.
  LpipsModel(const std::string& path, detect::Backend backend, int threads, cv::Size frame_size);
  double distance(const cv::Mat& pred_bgr, const cv::Mat& ref_bgr);
  cv::Size input_size() const { return size_; }

 private:
  std::string path_;
  cv::Size size_;
  std::unique_ptr<detect::InferenceModel> model_;
  std::vector<float> pair_;
};

// An I3D-style video network for FVD: one input of 1×3×T×H×W (NCTHW) or 1×T×H×W×3 (NTHWC), RGB
// in [−1, 1], read from the model's input shape (dynamic dimensions: T 16, 224×224, the FVD
// convention); its first output, flattened, is the clip's feature vector. Each video is cut into
// clips of T frames with stride T; a last partial clip is left out.
class FvdFeatures {
 public:
  FvdFeatures(const std::string& path, detect::Backend backend, int threads);
  // A frame of the prediction (reference = false) or the reference, in order.
  void add(const cv::Mat& bgr, bool reference);
  const std::vector<Eigen::VectorXd>& features(bool reference) const { return features_[reference]; }
  int clip_length() const { return frames_; }
  std::string describe() const;  // the model file and its clip shape

 private:
  std::string path_;
  bool channels_last_ = false;
  int frames_ = 0;
  cv::Size size_;
  std::unique_ptr<detect::InferenceModel> model_;
  std::vector<float> clip_[2];
  int filled_[2] = {0, 0};
  std::vector<Eigen::VectorXd> features_[2];
};

}  // namespace doppel::apps
