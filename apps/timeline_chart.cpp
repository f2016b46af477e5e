#include "apps/timeline_chart.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "apps/chart.h"

namespace doppel::apps {

namespace {

constexpr int kWidth = 960, kHeight = 720;
constexpr int kLeft = 90, kRight = 30, kTop = 50, kBottom = 60, kGap = 50;

struct Line {
  std::string label;
  std::vector<double> values;  // one per row
};

// One panel: its lines over the rows' seconds, the y range fitted to them, ticks on both axes
// (the x labels only where `x_labels`), the y axis named, a legend top left.
void panel(cv::Mat3b& image, const cv::Rect& plot, const std::vector<TimelineRow>& rows, double x1,
           const std::vector<Line>& lines, const std::string& y_name, bool x_labels) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Line& l : lines)
    for (double v : l.values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) lo = 0, hi = 1;
  if (hi - lo < 1) lo -= 0.5, hi = lo + 1;
  const double y_step = chart::tick_step(hi - lo, 5);
  const double y0 = std::floor(lo / y_step) * y_step, y1 = std::max(std::ceil(hi / y_step) * y_step, y0 + y_step);
  const double x_step = chart::tick_step(x1, 8);
  auto px = [&](double s) { return plot.x + static_cast<int>(std::lround(s / x1 * plot.width)); };
  auto py = [&](double v) { return plot.br().y - static_cast<int>(std::lround((v - y0) / (y1 - y0) * plot.height)); };

  for (int i = 0; i * x_step <= x1 + x_step / 2; ++i) {
    const double s = i * x_step;
    cv::line(image, {px(s), plot.y}, {px(s), plot.br().y}, chart::kGrid, 1);
    cv::line(image, {px(s), plot.br().y}, {px(s), plot.br().y + 6}, chart::kInk, 1);
    if (x_labels) chart::text(image, chart::tick_label(s, x_step), {px(s), plot.br().y + 10}, 0.45, 1, 0.5, 0);
  }
  for (int i = 0; y0 + i * y_step <= y1 + y_step / 2; ++i) {
    const double v = y0 + i * y_step;
    cv::line(image, {plot.x, py(v)}, {plot.br().x, py(v)}, chart::kGrid, 1);
    cv::line(image, {plot.x - 6, py(v)}, {plot.x, py(v)}, chart::kInk, 1);
    chart::text(image, chart::tick_label(v, y_step), {plot.x - 10, py(v)}, 0.45, 1, 1, 0.5);
  }
  for (size_t k = 0; k < lines.size(); ++k) {
    std::vector<cv::Point> points;
    for (size_t r = 0; r < rows.size(); ++r) points.emplace_back(px(rows[r].seconds), py(lines[k].values[r]));
    cv::polylines(image, points, false, chart::colour(k), 2, cv::LINE_AA);
    const int y = plot.y + 10 + 20 * static_cast<int>(k);
    cv::rectangle(image, cv::Rect(plot.x + 10, y, 14, 12), chart::colour(k), cv::FILLED);
    chart::text(image, lines[k].label, {plot.x + 30, y + 6}, 0.45, 1, 0, 0.5);
  }
  cv::rectangle(image, plot, chart::kInk, 1);
  chart::vertical_text(image, y_name, {22, plot.y + plot.height / 2}, 0.5);
}

}  // namespace

cv::Mat3b timeline_chart(const std::vector<TimelineRow>& rows, const std::string& title) {
  cv::Mat3b image(kHeight, kWidth, cv::Vec3b(255, 255, 255));
  const int width = kWidth - kLeft - kRight, height = (kHeight - kTop - kBottom - kGap) / 2;
  const cv::Rect top(kLeft, kTop, width, height), bottom(kLeft, kTop + height + kGap, width, height);
  double x1 = 1;
  for (const TimelineRow& r : rows) x1 = std::max(x1, r.seconds);
  Line rss{"resident MB", {}}, p50{"latency p50", {}}, p95{"latency p95", {}};
  for (const TimelineRow& r : rows) {
    rss.values.push_back(r.rss_mb);
    p50.values.push_back(r.latency_p50_ms);
    p95.values.push_back(r.latency_p95_ms);
  }
  panel(image, top, rows, x1, {rss}, "resident memory (MB)", false);
  panel(image, bottom, rows, x1, {p50, p95}, "latency of the interval's frames (ms)", true);
  chart::text(image, title, {kWidth / 2, 18}, 0.6, 1, 0.5, 0);
  chart::text(image, "seconds since the run started", {kLeft + width / 2, kHeight - 25}, 0.5, 1, 0.5, 0);
  return image;
}

}  // namespace doppel::apps
