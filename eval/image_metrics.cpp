#include "eval/image_metrics.h"

#include <cmath>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::eval {
namespace {

std::string size_of(const cv::Mat& m) { return std::to_string(m.cols) + "×" + std::to_string(m.rows); }
std::string describe(const cv::Mat& m) { return size_of(m) + " " + cv::typeToString(m.type()); }

// Throws unless a and b are same-size 8-bit images of 1 or 3 channels and the mask (if any) is an
// 8-bit single-channel image of their size with at least one scored pixel.
void check(const char* metric, const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const std::string what = std::string(metric) + ": ";
  if (a.empty() || b.empty()) throw UsageError(what + "an image is empty");
  if (a.size() != b.size() || a.type() != b.type())
    throw UsageError(what + "images differ (" + describe(a) + " vs " + describe(b) + ")");
  if (a.depth() != CV_8U || (a.channels() != 1 && a.channels() != 3))
    throw UsageError(what + "images must be 8-bit with 1 or 3 channels, not " + describe(a));
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1 || mask.size() != a.size())
    throw UsageError(what + "mask must be 8-bit single-channel " + size_of(a) + ", not " + describe(mask));
  if (cv::countNonZero(mask) == 0) throw UsageError(what + "mask selects no pixel");
}

// The SSIM map of two single-channel CV_64F images.
cv::Mat ssim_map(const cv::Mat& x, const cv::Mat& y) {
  constexpr double C1 = (0.01 * 255) * (0.01 * 255);
  constexpr double C2 = (0.03 * 255) * (0.03 * 255);
  const auto blur = [](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, {11, 11}, 1.5, 1.5, cv::BORDER_REFLECT_101);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat mxx = mx.mul(mx), myy = my.mul(my), mxy = mx.mul(my);
  const cv::Mat vx = blur(x.mul(x)) - mxx;
  const cv::Mat vy = blur(y.mul(y)) - myy;
  const cv::Mat cxy = blur(x.mul(y)) - mxy;
  cv::Mat num = (2 * mxy + C1).mul(2 * cxy + C2);
  cv::Mat den = (mxx + myy + C1).mul(vx + vy + C2);
  cv::Mat map;
  cv::divide(num, den, map);
  return map;
}

cv::Mat luminance(const cv::Mat& m) {
  cv::Mat grey;
  if (m.channels() == 3) {
    // BT.601 luma on the exact values, not rounded to 8 bits as cv::cvtColor would.
    cv::Mat f;
    m.convertTo(f, CV_64F);
    cv::transform(f, grey, cv::Matx13d(0.114, 0.587, 0.299));
  } else {
    m.convertTo(grey, CV_64F);
  }
  return grey;
}

}  // namespace

double ssim(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, bool colour) {
  check("ssim", a, b, mask);
  if (!colour || a.channels() == 1) return cv::mean(ssim_map(luminance(a), luminance(b)), mask)[0];
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::Mat ca[3], cb[3];
  cv::split(fa, ca);
  cv::split(fb, cb);
  double sum = 0;
  for (int c = 0; c < 3; ++c) sum += cv::mean(ssim_map(ca[c], cb[c]), mask)[0];
  return sum / 3;
}

double mse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  check("mse", a, b, mask);
  cv::Mat d;
  cv::absdiff(a, b, d);
  d.convertTo(d, CV_64F);
  const cv::Scalar per_channel = cv::mean(d.mul(d), mask);
  double sum = 0;
  for (int c = 0; c < a.channels(); ++c) sum += per_channel[c];
  return sum / a.channels();
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const double e = mse(a, b, mask);
  if (e == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / e);
}

}  // namespace doppel::eval
