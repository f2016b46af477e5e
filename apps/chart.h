// What the report charts share (apps/latency_histogram, apps/timeline_chart): one look — ink,
// grid, a colour per series —, round tick steps, text anchored where it is wanted.
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace doppel::apps::chart {

inline const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Series colour i (BGR: blue, orange, green, red, purple, brown, then again).
cv::Scalar colour(size_t i);
// A round tick step (1, 2 or 5 × 10^k) giving about `ticks` intervals over `span` (> 0).
double tick_step(double span, int ticks);
// `value` with as many decimals as a tick step of `step` needs.
std::string tick_label(double value, double step);
// `s` placed so that the point (align_x, align_y) of its box (0 = left / top, 1 = right / bottom)
// is at `anchor`.
void text(cv::Mat3b& image, const std::string& s, cv::Point anchor, double scale, int thickness, double align_x,
          double align_y);
// Text turned a quarter left (reading upward), centred on `centre`.
void vertical_text(cv::Mat3b& image, const std::string& s, cv::Point centre, double scale);

}  // namespace doppel::apps::chart
