// Exemplar-based inpainting (Criminisi, Pérez and Toyama 2004), as the paper fills the background
// it never saw: patches on the fill front are filled in order of priority (confidence × the
// strength of the isophotes that hit the front), each by copying the best-matching fully known
// patch, so linear structure and texture continue into the hole.
#pragma once

#include <opencv2/core.hpp>

namespace doppel::render {

// Fills the pixels of `bgr` (8-bit BGR) where `hole_mask` (8-bit, its size) is non-zero. `patch`
// is the odd side of the square patches; source patches are searched within `search_radius` pixels
// of the patch being filled (doubled until one fully known patch is found), by the sum of squared
// differences over the target patch's known pixels. Offline / quality preset cost: seconds for a
// person-sized hole at 720p (bench/background_bench.cpp). Throws UsageError on bad input or when
// the image has no fully known patch to copy from.
cv::Mat exemplar_inpaint(const cv::Mat& bgr, const cv::Mat& hole_mask, int patch = 9, int search_radius = 40);

}  // namespace doppel::render
