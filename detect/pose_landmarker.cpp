#include "detect/pose_landmarker.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/model_files.h"

namespace doppel::detect {

namespace {

constexpr int input_size = 256;
constexpr int model_landmarks = 39;  // 33 body landmarks + 6 auxiliary ones
constexpr int hip_center_aux = 33, size_point_aux = 34;

float sigmoid(float x) {
  return 1.0f / (1.0f + std::exp(-x));
}

std::string model_name(std::string_view model) {
  if (model != "lite" && model != "full" && model != "heavy")
    throw UsageError("detect.model must be lite, full or heavy, not \"" + std::string(model) +
                     "\"");
  return "pose_landmark_" + std::string(model);
}

// MediaPipe refines each landmark from its heatmap (RefineLandmarksFromHeatmapCalculator,
// kernel 7): where the heatmap is confident near the regressed point, the point moves to the
// confidence-weighted mean of the heatmap cells around it. `lm` holds 39 × 5 values in crop
// pixels; `heatmap` is [64, 64, 39] logits, each cell covering 4 × 4 crop pixels.
void refine_from_heatmap(std::vector<float>& lm, const std::vector<float>& heatmap, int cells) {
  constexpr int half_kernel = 3;
  constexpr float min_confidence = 0.5f;
  const float cell = float(input_size) / float(cells);
  for (int i = 0; i < model_landmarks; ++i) {
    const int cx = int(std::floor(lm[5 * i] / cell)), cy = int(std::floor(lm[5 * i + 1] / cell));
    if (cx < 0 || cx >= cells || cy < 0 || cy >= cells) continue;
    float sum = 0, sx = 0, sy = 0, best = 0;
    for (int y = std::max(0, cy - half_kernel); y <= std::min(cells - 1, cy + half_kernel); ++y)
      for (int x = std::max(0, cx - half_kernel); x <= std::min(cells - 1, cx + half_kernel); ++x) {
        const float c = sigmoid(heatmap[(size_t(y) * cells + x) * model_landmarks + i]);
        sum += c;
        sx += c * float(x);
        sy += c * float(y);
        best = std::max(best, c);
      }
    if (best < min_confidence || sum <= 0) continue;
    // Cell x maps to crop pixel x·cell (its corner, not its centre), as in MediaPipe's
    // calculator; on the COCO test images that is also the closer of the two readings.
    lm[5 * i] = sx / sum * cell;
    lm[5 * i + 1] = sy / sum * cell;
  }
}

// The image pixels a warp of `crop` by `to_image` (crop pixel → image pixel) can make non-zero:
// those whose source point falls within a pixel of the crop's non-zero box, the reach of
// bilinear interpolation, plus a pixel for the warp's fixed-point rounding. The person covers
// about 40 % of the region's square, so the mask is warped over that share of it only.
cv::Rect mask_area(const cv::Mat1b& crop, const cv::Matx23f& to_image) {
  const cv::Rect nonzero = cv::boundingRect(crop);
  if (nonzero.empty()) return {};
  std::vector<cv::Point2f> corners;
  for (const float x : {nonzero.x - 1.0f, static_cast<float>(nonzero.br().x)})
    for (const float y : {nonzero.y - 1.0f, static_cast<float>(nonzero.br().y)})
      corners.push_back(to_image * cv::Vec3f(x, y, 1));
  float lo_x = corners[0].x, hi_x = lo_x, lo_y = corners[0].y, hi_y = lo_y;
  for (const cv::Point2f& c : corners) {
    lo_x = std::min(lo_x, c.x), hi_x = std::max(hi_x, c.x);
    lo_y = std::min(lo_y, c.y), hi_y = std::max(hi_y, c.y);
  }
  const int x0 = static_cast<int>(std::floor(lo_x)) - 1, y0 = static_cast<int>(std::floor(lo_y)) - 1;
  const int x1 = static_cast<int>(std::ceil(hi_x)) + 2, y1 = static_cast<int>(std::ceil(hi_y)) + 2;
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

PoseLandmarker::PoseLandmarker(Backend backend, const std::filesystem::path& models, int threads,
                               std::string_view model)
    : model_(load_model_file(backend, onnx_path(models, model_name(model), flavour_for(backend)),
                             threads)) {}

LandmarkOutput PoseLandmarker::run(const cv::Mat& bgr, const RotatedRoi& roi) {
  const cv::Matx23f to_image = crop_to_image(roi, input_size);
  // Outside the image the border is replicated, as MediaPipe's ImageToTensor does by default.
  cv::warpAffine(bgr, crop_, to_image, {input_size, input_size},
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  cv::cvtColor(crop_, rgb_, cv::COLOR_BGR2RGB);
  rgb_.convertTo(float_, CV_32FC3, 1.0 / 255.0);
  const auto& out = model_->run({float_.ptr<float>(), size_t(input_size) * input_size * 3});
  if (out.size() != 5 || out[0].data.size() != model_landmarks * 5 ||
      out[2].data.size() != size_t(input_size) * input_size || out[3].shape.size() != 4 ||
      out[3].shape[1] != out[3].shape[2] || out[3].shape[3] != model_landmarks ||
      out[4].data.size() != model_landmarks * 3)
    throw InputError("pose landmark model has unexpected outputs: run scripts/bootstrap.sh");

  LandmarkOutput result;
  PoseResult& pose = result.pose;
  pose.roi = roi;
  pose.presence = out[1].data[0];  // already a probability (the model ends in a sigmoid)
  landmarks_ = out[0].data;
  refine_from_heatmap(landmarks_, out[3].data, int(out[3].shape[1]));
  const auto& lm = landmarks_;
  auto image_point = [&](int i) {
    return crop_point_to_image(roi, input_size, {lm[5 * i], lm[5 * i + 1]});
  };
  const float z_scale = roi.side / float(input_size);
  for (int i = 0; i < pose_landmark_count; ++i) {
    cv::Point2f p = image_point(i);
    pose.landmarks[i] = {p.x, p.y, lm[5 * i + 2] * z_scale, sigmoid(lm[5 * i + 3]),
                         sigmoid(lm[5 * i + 4])};
  }
  result.next = roi_from_alignment(image_point(hip_center_aux), image_point(size_point_aux));

  // World landmarks are in the crop's frame: undo the crop's rotation about the camera axis.
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  const auto& w = out[4].data;
  for (int i = 0; i < pose_landmark_count; ++i)
    pose.world[i] = {c * w[3 * i] - s * w[3 * i + 1], s * w[3 * i] + c * w[3 * i + 1],
                     w[3 * i + 2]};

  // A read-only view of the model's output (cv::Mat has no const-data constructor).
  const cv::Mat logits(input_size, input_size, CV_32F, const_cast<float*>(out[2].data.data()));
  cv::exp(-logits, probability_);
  probability_ = 1.0 / (1.0 + probability_);
  probability_.convertTo(probability8_, CV_8U, 255.0);
  pose.mask_area = mask_area(probability8_, to_image) & roi_bounds(roi) & cv::Rect({}, bgr.size());
  if (!pose.mask_area.empty()) {
    cv::Matx23f to_area = to_image;
    to_area(0, 2) -= float(pose.mask_area.x);
    to_area(1, 2) -= float(pose.mask_area.y);
    cv::warpAffine(probability8_, pose.mask, to_area, pose.mask_area.size(), cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, cv::Scalar());
  }
  return result;
}

}  // namespace doppel::detect
