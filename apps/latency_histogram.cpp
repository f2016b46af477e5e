#include "apps/latency_histogram.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "apps/chart.h"

namespace doppel::apps {

using chart::kFont;
using chart::kGrid;
using chart::kInk;
using chart::text;
using chart::tick_label;
using chart::tick_step;
using chart::vertical_text;

namespace {

constexpr int kWidth = 960, kHeight = 560;
constexpr int kLeft = 80, kRight = 30, kTop = 50, kBottom = 70;
constexpr int kBins = 40;
}  // namespace

cv::Mat3b latency_histogram(const std::vector<LatencySamples>& runs, const std::string& title) {
  cv::Mat3b image(kHeight, kWidth, cv::Vec3b(255, 255, 255));
  const cv::Rect plot(kLeft, kTop, kWidth - kLeft - kRight, kHeight - kTop - kBottom);

  double lo = INFINITY, hi = -INFINITY;
  for (const auto& run : runs)
    for (const auto& [v, n] : run.ms) {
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

  std::vector<std::vector<int64_t>> counts(runs.size(), std::vector<int64_t>(kBins, 0));
  int64_t most = 1;
  for (size_t r = 0; r < runs.size(); ++r)
    for (const auto& [v, n] : runs[r].ms) {
      const int b = std::clamp(static_cast<int>((v - x0) / bin), 0, kBins - 1);
      most = std::max(most, counts[r][b] += n);
    }
  const double y_step = std::max(1.0, tick_step(static_cast<double>(most), 5));
  const double y1 = std::ceil(static_cast<double>(most) / y_step) * y_step;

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
      outline.emplace_back(px(x0 + b * bin), py(static_cast<double>(counts[r][b])));
      outline.emplace_back(px(x0 + (b + 1) * bin), py(static_cast<double>(counts[r][b])));
    }
    outline.emplace_back(px(x1), py(0));
    const cv::Scalar colour = chart::colour(r);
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
    cv::rectangle(image, cv::Rect(box.x + 8, y + 2, 14, 12), chart::colour(r), cv::FILLED);
    text(image, runs[r].label, {box.x + 28, y + 8}, 0.45, 1, 0, 0.5);
  }
  return image;
}

}  // namespace doppel::apps
