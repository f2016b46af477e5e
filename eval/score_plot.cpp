#include "eval/score_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::eval {
namespace {

const cv::Scalar ink(40, 40, 40), grid(225, 225, 225), ssim_colour(190, 90, 0), psnr_colour(30, 30, 200);
constexpr int font = cv::FONT_HERSHEY_SIMPLEX;
constexpr double text_scale = 0.45;

// 1, 2 or 5 × 10^n, the smallest giving at most `ticks` intervals over `range`.
double nice_step(double range, int ticks) {
  const double raw = range / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw * (1 - 1e-9)) return m * p;
  return 10 * p;
}

std::string label(double v, double step) {
  char buf[32];
  const int decimals = std::clamp(int(-std::floor(std::log10(step) + 1e-9)), 0, 4);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Text whose vertical centre is at.y; align_x 0 = starts at at.x, 0.5 = centred, 1 = ends there.
void text(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& colour, double align_x = 0) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, font, text_scale, 1, &base);
  cv::putText(img, s, {at.x - int(align_x * sz.width), at.y + sz.height / 2}, font, text_scale, colour, 1,
              cv::LINE_AA);
}

struct Axis {
  double lo, hi;
  int pixel_lo, pixel_hi;  // where lo and hi land
  int at(double v) const { return int(std::lround(pixel_lo + (v - lo) / (hi - lo) * (pixel_hi - pixel_lo))); }
};

}  // namespace

cv::Mat score_plot(const VideoScoreReport& report, cv::Size size) {
  if (size.width < 480 || size.height < 240)
    throw UsageError("score plot: " + std::to_string(size.width) + "×" + std::to_string(size.height) +
                     " is too small (at least 480×240)");
  cv::Mat img(size, CV_8UC3, cv::Scalar::all(255));
  const cv::Rect area(80, 50, size.width - 160, size.height - 110);

  double ssim_min = 1, psnr_min = std::numeric_limits<double>::infinity(), psnr_max = -psnr_min;
  for (const FrameScore& f : report.frames) {
    if (f.status != FrameScore::Status::scored) continue;
    ssim_min = std::min(ssim_min, f.ssim);
    if (std::isfinite(f.psnr)) {
      psnr_min = std::min(psnr_min, f.psnr);
      psnr_max = std::max(psnr_max, f.psnr);
    }
  }
  double s_lo = std::max(-1.0, std::floor(ssim_min * 10) / 10);
  if (s_lo >= 1) s_lo = 0.9;
  double p_lo = 0, p_hi = 50;
  if (psnr_min <= psnr_max) {
    p_lo = std::floor(psnr_min / 5) * 5;
    p_hi = std::max(p_lo + 5, std::ceil(psnr_max / 5) * 5);
  }
  const int last = int(std::max<int64_t>(1, report.pred_frames - 1));
  const Axis x{0, double(last), area.x, area.x + area.width};
  const Axis ys{s_lo, 1, area.y + area.height, area.y};
  const Axis yp{p_lo, p_hi, area.y + area.height, area.y};

  // Grid and ticks: frames below, SSIM left, PSNR right.
  const double xstep = std::max(1.0, nice_step(last, 10));
  for (double v = 0; v <= last + 1e-9; v += xstep) {
    cv::line(img, {x.at(v), area.y}, {x.at(v), area.y + area.height}, grid);
    text(img, label(v, xstep), {x.at(v), area.y + area.height + 14}, ink, 0.5);
  }
  const double sstep = nice_step(1 - s_lo, 8);
  for (double v = s_lo; v <= 1 + 1e-9; v += sstep) {
    cv::line(img, {area.x, ys.at(v)}, {area.x + area.width, ys.at(v)}, grid);
    text(img, label(v, sstep), {area.x - 6, ys.at(v)}, ssim_colour, 1);
  }
  const double pstep = nice_step(p_hi - p_lo, 8);
  for (double v = p_lo; v <= p_hi + 1e-9; v += pstep) {
    cv::line(img, {area.x + area.width, yp.at(v)}, {area.x + area.width + 4, yp.at(v)}, ink);
    text(img, label(v, pstep), {area.x + area.width + 7, yp.at(v)}, psnr_colour, 0);
  }
  cv::rectangle(img, area, ink);
  text(img, "prediction frame k", {area.x + area.width / 2, area.y + area.height + 38}, ink, 0.5);
  text(img, "SSIM", {area.x, area.y - 12}, ssim_colour, 0.5);
  text(img, "PSNR (dB)", {area.x + area.width, area.y - 12}, psnr_colour, 0.5);
  std::string title = report.pred + " vs " + report.ref + ", window " + std::to_string(report.window);
  if (!report.mask.empty()) title += ", masked";
  text(img, title, {size.width / 2, 16}, ink, 0.5);

  // Curves: a segment joins consecutive scored frames; a lone scored frame is a dot.
  const FrameScore* prev = nullptr;
  const auto p_at = [&](const FrameScore& f) {
    return cv::Point(x.at(double(f.k)), std::isfinite(f.psnr) ? yp.at(f.psnr) : area.y);
  };
  for (const FrameScore& f : report.frames) {
    if (f.status != FrameScore::Status::scored) {
      prev = nullptr;
      continue;
    }
    const cv::Point s(x.at(double(f.k)), ys.at(f.ssim)), p = p_at(f);
    if (prev) {
      cv::line(img, {x.at(double(prev->k)), ys.at(prev->ssim)}, s, ssim_colour, 2, cv::LINE_AA);
      cv::line(img, p_at(*prev), p, psnr_colour, 2, cv::LINE_AA);
    } else {
      cv::circle(img, s, 2, ssim_colour, cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, 2, psnr_colour, cv::FILLED, cv::LINE_AA);
    }
    if (!std::isfinite(f.psnr))
      cv::drawMarker(img, p, psnr_colour, cv::MARKER_TRIANGLE_DOWN, 8, 1, cv::LINE_AA);
    prev = &f;
  }

  // Legend, top right inside the plot.
  const cv::Rect legend(area.x + area.width - 250, area.y + 10, 240, 46);
  const cv::Point corner = legend.tl();
  cv::rectangle(img, legend, cv::Scalar::all(255), cv::FILLED);
  cv::rectangle(img, legend, ink);
  cv::line(img, corner + cv::Point(8, 14), corner + cv::Point(34, 14), ssim_colour, 2, cv::LINE_AA);
  text(img, "SSIM (left)", corner + cv::Point(42, 14), ink);
  cv::line(img, corner + cv::Point(8, 32), corner + cv::Point(34, 32), psnr_colour, 2, cv::LINE_AA);
  text(img, "PSNR dB (right; inf: top)", corner + cv::Point(42, 32), ink);
  return img;
}

}  // namespace doppel::eval
