#include "eval/image_metrics.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::eval {
namespace {

std::string size_of(const cv::Mat& m) { return std::to_string(m.cols) + "×" + std::to_string(m.rows); }
std::string describe(const cv::Mat& m) { return size_of(m) + " " + cv::typeToString(m.type()); }

void check_image(const std::string& what, const cv::Mat& m) {
  if (m.empty()) throw UsageError(what + "an image is empty");
  if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3))
    throw UsageError(what + "images must be 8-bit with 1 or 3 channels, not " + describe(m));
}

// Throws unless the mask (if any) is an 8-bit single-channel image of `size` with at least one
// scored pixel.
void check_mask(const std::string& what, const cv::Mat& mask, cv::Size size) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1 || mask.size() != size)
    throw UsageError(what + "mask must be 8-bit single-channel " + std::to_string(size.width) + "×" +
                     std::to_string(size.height) + ", not " + describe(mask));
  if (cv::countNonZero(mask) == 0) throw UsageError(what + "mask selects no pixel");
}

// Throws unless a and b are same-size 8-bit images of 1 or 3 channels and the mask is fit for them.
void check(const char* metric, const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const std::string what = std::string(metric) + ": ";
  if (a.empty() || b.empty()) throw UsageError(what + "an image is empty");
  if (a.size() != b.size() || a.type() != b.type())
    throw UsageError(what + "images differ (" + describe(a) + " vs " + describe(b) + ")");
  check_image(what, a);
  check_mask(what, mask, a.size());
}

constexpr double C1 = (0.01 * 255) * (0.01 * 255);
constexpr double C2 = (0.03 * 255) * (0.03 * 255);

void gaussian(const cv::Mat& m, cv::Mat& out) {
  cv::GaussianBlur(m, out, {11, 11}, 1.5, 1.5, cv::BORDER_REFLECT_101);
}

// Large fresh buffers cost page faults on first touch, which dominate a frame's scoring when a
// video is scored frame after frame: the intermediates are kept per thread and reused.
struct Scratch {
  cv::Mat wide, product, blurred;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Mean and variance of p.x, into p's own buffers.
void fill_moments(SsimStats::Plane& p) {
  Scratch& s = scratch();
  gaussian(p.x, p.mean);
  cv::multiply(p.x, p.x, s.product);
  gaussian(s.product, p.variance);
  cv::multiply(p.mean, p.mean, s.product);
  cv::subtract(p.variance, s.product, p.variance);
}

// The mean SSIM map of two planes over the mask's non-zero pixels (all if empty); one pass, so
// no map is stored.
double mean_ssim(const SsimStats::Plane& a, const SsimStats::Plane& b, const cv::Mat& mask) {
  Scratch& s = scratch();
  cv::multiply(a.x, b.x, s.product);
  gaussian(s.product, s.blurred);
  const cv::Mat& cross = s.blurred;
  double total = 0;
  int64_t n = 0;
  for (int r = 0; r < cross.rows; ++r) {
    const double* ma = a.mean.ptr<double>(r);
    const double* mb = b.mean.ptr<double>(r);
    const double* va = a.variance.ptr<double>(r);
    const double* vb = b.variance.ptr<double>(r);
    const double* xy = cross.ptr<double>(r);
    const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
    for (int c = 0; c < cross.cols; ++c) {
      if (m && !m[c]) continue;
      const double covariance = xy[c] - ma[c] * mb[c];
      total += (2 * ma[c] * mb[c] + C1) * (2 * covariance + C2) /
               ((ma[c] * ma[c] + mb[c] * mb[c] + C1) * (va[c] + vb[c] + C2));
      ++n;
    }
  }
  return total / double(n);
}

void luminance(const cv::Mat& m, cv::Mat& grey) {
  if (m.channels() == 3) {
    // BT.601 luma on the exact values, not rounded to 8 bits as cv::cvtColor would.
    cv::Mat& f = scratch().wide;
    m.convertTo(f, CV_64F);
    cv::transform(f, grey, cv::Matx13d(0.114, 0.587, 0.299));
  } else {
    m.convertTo(grey, CV_64F);
  }
}

}  // namespace

void ssim_stats(const cv::Mat& image, bool colour, SsimStats& stats) {
  check_image("ssim: ", image);
  stats.planes.resize(!colour || image.channels() == 1 ? 1 : 3);
  if (stats.planes.size() == 1) {
    luminance(image, stats.planes[0].x);
  } else {
    cv::Mat& f = scratch().wide;
    image.convertTo(f, CV_64F);
    for (int c = 0; c < 3; ++c) cv::extractChannel(f, stats.planes[c].x, c);
  }
  for (auto& p : stats.planes) fill_moments(p);
}

SsimStats ssim_stats(const cv::Mat& image, bool colour) {
  SsimStats stats;
  ssim_stats(image, colour, stats);
  return stats;
}

double ssim(const SsimStats& a, const SsimStats& b, const cv::Mat& mask) {
  if (a.planes.empty() || b.planes.empty()) throw UsageError("ssim: an image is empty");
  const cv::Size size = a.planes[0].x.size();
  if (a.planes.size() != b.planes.size() || size != b.planes[0].x.size())
    throw UsageError("ssim: images differ (" + size_of(a.planes[0].x) + " " + std::to_string(a.planes.size()) +
                     " planes vs " + size_of(b.planes[0].x) + " " + std::to_string(b.planes.size()) + ")");
  check_mask("ssim: ", mask, size);
  double sum = 0;
  for (size_t c = 0; c < a.planes.size(); ++c) sum += mean_ssim(a.planes[c], b.planes[c], mask);
  return sum / double(a.planes.size());
}

double ssim(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, bool colour) {
  check("ssim", a, b, mask);
  return ssim(ssim_stats(a, colour), ssim_stats(b, colour), mask);
}

double mse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  check("mse", a, b, mask);
  // Integer sums: exact, and no image-sized temporaries.
  const int values = a.cols * a.channels();
  int64_t total = 0, pixels = 0;
  for (int r = 0; r < a.rows; ++r) {
    const uint8_t* pa = a.ptr<uint8_t>(r);
    const uint8_t* pb = b.ptr<uint8_t>(r);
    const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
    for (int i = 0; i < values; ++i) {
      if (m && !m[i / a.channels()]) continue;
      const int d = int(pa[i]) - int(pb[i]);
      total += d * d;
    }
    pixels += m ? cv::countNonZero(cv::Mat(1, a.cols, CV_8UC1, const_cast<uint8_t*>(m))) : a.cols;
  }
  return double(total) / (double(pixels) * a.channels());
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const double e = mse(a, b, mask);
  if (e == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / e);
}

}  // namespace doppel::eval
