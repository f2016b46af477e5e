#include "apps/chart.h"

#include <cmath>
#include <iterator>

#include <fmt/format.h>

namespace doppel::apps::chart {

cv::Scalar colour(size_t i) {
  static const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},
                                       {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};
  return colours[i % std::size(colours)];
}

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

}  // namespace doppel::apps::chart
