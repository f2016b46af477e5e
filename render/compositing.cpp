#include "render/compositing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::render {
namespace {

std::string describe(const cv::Mat& m) {
  return m.empty() ? std::string("empty")
                   : std::to_string(m.cols) + "×" + std::to_string(m.rows) + " " + cv::typeToString(m.type());
}

}  // namespace

void composite(const cv::Mat& layer_bgra, const cv::Mat& background_bgr, cv::Mat& out_bgr) {
  if (layer_bgra.type() != CV_8UC4 || background_bgr.type() != CV_8UC3 || layer_bgra.size() != background_bgr.size())
    throw std::logic_error(
        "composite: needs an 8-bit BGRA layer and an 8-bit BGR background of one size, not " +
        describe(layer_bgra) + " over " + describe(background_bgr));
  out_bgr.create(background_bgr.size(), CV_8UC3);
  for (int y = 0; y < background_bgr.rows; ++y) {
    const auto* l = layer_bgra.ptr<std::uint8_t>(y);
    const auto* b = background_bgr.ptr<std::uint8_t>(y);
    auto* o = out_bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < background_bgr.cols; ++x, l += 4, b += 3, o += 3) {
      const int a = l[3];
      // Most pixels are either side of the silhouette, where the blend is one of the two exactly.
      if (a == 0) {
        if (o != b) o[0] = b[0], o[1] = b[1], o[2] = b[2];
      } else if (a == 255) {
        o[0] = l[0], o[1] = l[1], o[2] = l[2];
      } else {
        for (int c = 0; c < 3; ++c) o[c] = static_cast<std::uint8_t>((a * l[c] + (255 - a) * b[c] + 127) / 255);
      }
    }
  }
}

cv::Mat side_by_side(const cv::Mat& left, const cv::Mat& right) {
  if (left.empty() || right.empty() || left.type() != CV_8UC3 || right.type() != CV_8UC3)
    throw std::logic_error("side by side: needs two 8-bit BGR images, not " + describe(left) +
                           " and " + describe(right));
  cv::Mat scaled = right;
  if (right.rows != left.rows) {
    const int width = std::max(1, int(std::lround(double(right.cols) * left.rows / right.rows)));
    cv::resize(right, scaled, {width, left.rows}, 0, 0, cv::INTER_LINEAR);
  }
  cv::Mat out(left.rows, left.cols + scaled.cols, CV_8UC3);
  left.copyTo(out.colRange(0, left.cols));
  scaled.copyTo(out.colRange(left.cols, out.cols));
  return out;
}

}  // namespace doppel::render
