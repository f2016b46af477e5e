// A picture of a video score: per-frame SSIM and PSNR curves over the prediction's frames.
#pragma once

#include <opencv2/core.hpp>

#include "eval/video_scores.h"

namespace doppel::eval {

// BGR image of `size` (at least 480×240): SSIM on the left axis, PSNR in dB on the right, frame
// index below, a legend and a title. Frames not scored leave gaps; frames of infinite PSNR (equal
// to their match) sit on the top edge, marked.
cv::Mat score_plot(const VideoScoreReport& report, cv::Size size = {1200, 600});

}  // namespace doppel::eval
