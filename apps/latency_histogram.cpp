#include "apps/latency_histogram.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace doppel::apps {

namespace {

constexpr int kWidth = 960, kHeight = 560;
constexpr int kLeft = 80, kRight = 30, kTop = 50, kBottom = 70;
constexpr int kBins = 40;
constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
// BGR: blue, orange, green, red, purple, brown, then again.
const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}, {75, 86, 140}};

// A round tick step (1, 2 or 5 × 10^k) giving about `ticks` intervals over `span` (> 0).
double tick_step(double span, int ticks) {
  const double raw = span / ticks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * decade >= raw) return m * decade;
  return 10 * decade;
}

std::string tick_label(double value, double step) {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  return fmt::format("{:.{}f}", value, decimals);
}

void text(cv::Mat3b& image, const std::string& s, cv::Point anchor, double scale, int thickness, double align_x,
          double align_y) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &baseline);
  const cv::Point origin(anchor.x - static_cast<int>(align_x * size.width),
                         anchor.y + static_cast<int>((1 - align_y) * size.height));
  cv::putText(image, s, origin, kFont, scale, kInk, thickness, cv::LINE_AA);
}

// Text turned a quarter left (reading upward), centred on `centre`.
void vertical_text(cv::Mat3b& image, const std::string& s, cv::Point centre, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &baseline);
  cv::Mat3b strip(size.height + baseline + 4, size.width + 4, cv::Vec3b(255, 255, 255));
  cv::putText(strip, s, cv::Point(2, size.height + 2), kFont, scale, kInk, 1, cv::LINE_AA);
  cv::Mat3b turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect where(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  turned.copyTo(image(where & cv::Rect(0, 0, image.cols, image.rows)));
}

}  // namespace

cv::Mat3b latency_histogram(const std::vector<LatencySamples>& runs, const std::string& title) {
  cv::Mat3b image(kHeight, kWidth, cv::Vec3b(255, 255, 255));
  const cv::Rect plot(kLeft, kTop, kWidth - kLeft - kRight, kHeight - kTop - kBottom);

  double lo = INFINITY, hi = -INFINITY;
  for (const auto& run : runs)
    for (double v : run.ms) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) {  // no samples at all
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1) {  // one value, or nearly: a span of 1 ms around it
    lo = std::max(0.0, lo - 0.5);
    hi = lo + 1;
  }
  const double x_step = tick_step(hi - lo, 8);
  const double x0 = std::floor(lo / x_step) * x_step;
  const double x1 = std::max(std::ceil(hi / x_step) * x_step, x0 + x_step);
  const double bin = (x1 - x0) / kBins;

  std::vector<std::vector<int>> counts(runs.size(), std::vector<int>(kBins, 0));
  int most = 1;
  for (size_t r = 0; r < runs.size(); ++r)
    for (double v : runs[r].ms) {
      const int b = std::clamp(static_cast<int>((v - x0) / bin), 0, kBins - 1);
      most = std::max(most, ++counts[r][b]);
    }
  const double y_step = std::max(1.0, tick_step(most, 5));
  const double y1 = std::ceil(most / y_step) * y_step;

  auto px = [&](double v) { return plot.x + static_cast<int>(std::lround((v - x0) / (x1 - x0) * plot.width)); };
  auto py = [&](double c) { return plot.br().y - static_cast<int>(std::lround(c / y1 * plot.height)); };

  // Grid and ticks.
  for (int i = 0; x0 + i * x_step <= x1 + x_step / 2; ++i) {
    const double v = x0 + i * x_step;
    cv::line(image, {px(v), plot.y}, {px(v), plot.br().y}, kGrid, 1);
    cv::line(image, {px(v), plot.br().y}, {px(v), plot.br().y + 6}, kInk, 1);
    text(image, tick_label(v, x_step), {px(v), plot.br().y + 10}, 0.45, 1, 0.5, 0);
  }
  for (int i = 0; i * y_step <= y1 + y_step / 2; ++i) {
    const double c = i * y_step;
    cv::line(image, {plot.x, py(c)}, {plot.br().x, py(c)}, kGrid, 1);
    cv::line(image, {plot.x - 6, py(c)}, {plot.x, py(c)}, kInk, 1);
    text(image, tick_label(c, y_step), {plot.x - 10, py(c)}, 0.45, 1, 1, 0.5);
  }

  // One step outline per run over a translucent fill, so overlapping runs stay readable.
  for (size_t r = 0; r < runs.size(); ++r) {
    if (runs[r].ms.empty()) continue;
    std::vector<cv::Point> outline{{px(x0), py(0)}};
    for (int b = 0; b < kBins; ++b) {
      outline.emplace_back(px(x0 + b * bin), py(counts[r][b]));
      outline.emplace_back(px(x0 + (b + 1) * bin), py(counts[r][b]));
    }
    outline.emplace_back(px(x1), py(0));
    const cv::Scalar colour = kColours[r % std::size(kColours)];
    cv::Mat3b filled = image.clone();
    cv::fillPoly(filled, std::vector<std::vector<cv::Point>>{outline}, colour, cv::LINE_AA);
    cv::addWeighted(filled, 0.25, image, 0.75, 0, image);
    cv::polylines(image, outline, false, colour, 2, cv::LINE_AA);
  }
  cv::rectangle(image, plot, kInk, 1);

  text(image, title, {kWidth / 2, 18}, 0.6, 1, 0.5, 0);
  text(image, "end-to-end latency, capture to written (ms)", {plot.x + plot.width / 2, kHeight - 30}, 0.5, 1, 0.5, 0);
  vertical_text(image, "frames", {22, plot.y + plot.height / 2}, 0.5);

  // Legend, top right inside the plot.
  int widest = 0;
  for (const auto& run : runs) {
    int baseline = 0;
    widest = std::max(widest, cv::getTextSize(run.label, kFont, 0.45, 1, &baseline).width);
  }
  const int row = 20;
  const cv::Rect box(plot.br().x - widest - 44, plot.y + 8, widest + 36, row * static_cast<int>(runs.size()) + 8);
  if (!runs.empty()) {
    cv::rectangle(image, box, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(image, box, kGrid, 1);
  }
  for (size_t r = 0; r < runs.size(); ++r) {
    const int y = box.y + 6 + row * static_cast<int>(r);
    cv::rectangle(image, cv::Rect(box.x + 8, y + 2, 14, 12), kColours[r % std::size(kColours)], cv::FILLED);
    text(image, runs[r].label, {box.x + 28, y + 8}, 0.45, 1, 0, 0.5);
  }
  return image;
}

}  // namespace doppel::apps
