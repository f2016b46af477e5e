// Image similarity against known truth: how far a rendered or inpainted image is from the real
// one, as the paper scores its results (SSIM, MSE, PSNR).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace doppel::eval {

// SSIM (Wang et al. 2004): Gaussian window 11×11, σ 1.5, K1 0.01, K2 0.03, L 255, on luminance
// (BT.601 from BGR) unless `colour` (then the mean over the three channels); the mean of the SSIM
// map over `mask` (8-bit, non-zero = scored; empty = the whole image). Images: same size, 8-bit, 1
// or 3 channels. The map has the images' size: windows at the border see the image mirrored
// (BORDER_REFLECT_101), so every pixel, even at the edge, has a score.
double ssim(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = {}, bool colour = false);

// The half of SSIM that depends on one image alone: the planes it compares (luminance, or the
// three channels with `colour`), each as CV_64F with its Gaussian-weighted local mean and
// variance. Made once per frame, they let a frame be compared with many others at the cost of
// the cross term alone (the acceptance window's search).
struct SsimStats {
  struct Plane {
    cv::Mat x, mean, variance;
  };
  std::vector<Plane> planes;
};
SsimStats ssim_stats(const cv::Mat& image, bool colour = false);
// The same into `stats`, reusing its buffers (a video's frames are all of one size).
void ssim_stats(const cv::Mat& image, bool colour, SsimStats& stats);
// Exactly ssim(a, b, mask, colour) for the images the stats were made of.
double ssim(const SsimStats& a, const SsimStats& b, const cv::Mat& mask = {});

// Mean squared error on 0–255 intensities over all channels of the masked pixels.
double mse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = {});

// 10·log10(255²/MSE) dB, +inf when the images are equal (over the mask).
double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = {});

}  // namespace doppel::eval
