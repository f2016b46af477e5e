// Putting the rendered target over the clean background, and the source beside the result.
#pragma once

#include <opencv2/core.hpp>

namespace doppel::render {

// out = layer over background: per pixel a·layer + (1 − a)·background, a = layer alpha / 255
// (non-premultiplied colour, alpha = coverage), rounded to nearest. `layer_bgra` 8-bit BGRA and
// `background_bgr` 8-bit BGR of one size; `out_bgr` is (re)allocated to it and may be the
// background itself.
void composite(const cv::Mat& layer_bgra, const cv::Mat& background_bgr, cv::Mat& out_bgr);

// `left` | `right` in one image of left's height (source | result). Both 8-bit BGR; when the
// heights differ, `right` is scaled (aspect kept, bilinear) to left's height first.
cv::Mat side_by_side(const cv::Mat& left, const cv::Mat& right);

}  // namespace doppel::render
