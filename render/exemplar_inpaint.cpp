#include "render/exemplar_inpaint.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::render {
namespace {

// Keeps the fill moving by confidence alone where no isophote reaches the front (flat regions).
constexpr double kDataFloor = 1e-3;

class Filler {
 public:
  Filler(const cv::Mat& bgr, const cv::Mat& hole, int patch, int search)
      : image_(bgr.clone()), half_(patch / 2), search_(search), w_(bgr.cols), h_(bgr.rows) {
    filled_ = hole == 0;
    filled_.convertTo(confidence_, CV_32F, 1.0 / 255);
    // Source patch centres: the whole patch inside the image and originally known.
    cv::erode(filled_, source_, cv::getStructuringElement(cv::MORPH_RECT, {patch, patch}), {-1, -1}, 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
    if (cv::countNonZero(source_) == 0)
      throw UsageError("exemplar inpaint: the image has no fully known " + std::to_string(patch) + "×" +
                       std::to_string(patch) + " patch to copy from");
    stamp_ = cv::Mat::zeros(bgr.size(), CV_32S);
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x)
        if (on_front(x, y)) push(x, y);
  }

  cv::Mat run() {
    while (!queue_.empty()) {
      const auto [priority, x, y, stamp] = queue_.top();
      queue_.pop();
      if (filled(x, y) || stamp != stamp_.at<int>(y, x)) continue;
      fill(x, y);
    }
    return image_;
  }

 private:
  using Entry = std::tuple<double, int, int, int>;  // priority, x, y, stamp

  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w_ && y < h_; }
  bool filled(int x, int y) const { return filled_.at<std::uint8_t>(y, x) != 0; }
  bool on_front(int x, int y) const {
    if (filled(x, y)) return false;
    return (x > 0 && filled(x - 1, y)) || (x + 1 < w_ && filled(x + 1, y)) || (y > 0 && filled(x, y - 1)) ||
           (y + 1 < h_ && filled(x, y + 1));
  }
  double grey(int x, int y) const {
    const auto* p = image_.ptr<std::uint8_t>(y) + 3 * x;
    return (p[0] + p[1] + p[2]) / 3.0;
  }

  void push(int x, int y) {
    const int stamp = ++stamp_.at<int>(y, x);
    queue_.emplace(confidence(x, y) * (data(x, y) + kDataFloor), x, y, stamp);
  }

  double confidence(int x, int y) const {
    double sum = 0;
    int area = 0;
    for (int v = std::max(0, y - half_); v <= std::min(h_ - 1, y + half_); ++v)
      for (int u = std::max(0, x - half_); u <= std::min(w_ - 1, x + half_); ++u, ++area)
        if (filled(u, v)) sum += confidence_.at<float>(v, u);
    return sum / area;
  }

  // |isophote · front normal| / 255: the strongest isophote among the patch's filled pixels whose
  // neighbours are all filled, against the normal of the filled region's edge at (x, y).
  double data(int x, int y) const {
    double nx = 0, ny = 0;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        if (!inside(x + du, y + dv) || !filled(x + du, y + dv)) continue;
        const double weight = (du == 0 || dv == 0) ? 2 : 1;  // Sobel
        nx -= du * weight;
        ny -= dv * weight;
      }
    const double norm = std::hypot(nx, ny);
    if (norm == 0) return 0;
    nx /= norm;
    ny /= norm;
    double gx = 0, gy = 0, best = -1;
    for (int v = std::max(1, y - half_); v <= std::min(h_ - 2, y + half_); ++v)
      for (int u = std::max(1, x - half_); u <= std::min(w_ - 2, x + half_); ++u) {
        if (!filled(u, v) || !filled(u - 1, v) || !filled(u + 1, v) || !filled(u, v - 1) || !filled(u, v + 1))
          continue;
        const double ix = (grey(u + 1, v) - grey(u - 1, v)) / 2, iy = (grey(u, v + 1) - grey(u, v - 1)) / 2;
        if (ix * ix + iy * iy > best) {
          best = ix * ix + iy * iy;
          gx = ix;
          gy = iy;
        }
      }
    return std::abs(-gy * nx + gx * ny) / 255;
  }

  void fill(int x, int y) {
    // The target patch's known offsets (compared) and unknown ones (copied).
    known_.clear();
    unknown_.clear();
    for (int dv = -half_; dv <= half_; ++dv)
      for (int du = -half_; du <= half_; ++du) {
        if (!inside(x + du, y + dv)) continue;
        (filled(x + du, y + dv) ? known_ : unknown_).emplace_back(du, dv);
      }
    const cv::Point source = best_source(x, y);
    const float c = static_cast<float>(confidence(x, y));
    for (const auto& [du, dv] : unknown_) {
      const auto* from = image_.ptr<std::uint8_t>(source.y + dv) + 3 * (source.x + du);
      auto* to = image_.ptr<std::uint8_t>(y + dv) + 3 * (x + du);
      std::copy(from, from + 3, to);
      filled_.at<std::uint8_t>(y + dv, x + du) = 255;
      confidence_.at<float>(y + dv, x + du) = c;
    }
    // The front moved near this patch: the priorities there changed.
    const int reach = 2 * half_ + 1;
    for (int v = std::max(0, y - reach); v <= std::min(h_ - 1, y + reach); ++v)
      for (int u = std::max(0, x - reach); u <= std::min(w_ - 1, x + reach); ++u)
        if (on_front(u, v)) push(u, v);
  }

  cv::Point best_source(int x, int y) const {
    for (int radius = search_;; radius *= 2) {
      long best = std::numeric_limits<long>::max();
      cv::Point at(-1, -1);
      for (int v = std::max(half_, y - radius); v <= std::min(h_ - 1 - half_, y + radius); ++v) {
        const auto* ok = source_.ptr<std::uint8_t>(v);
        for (int u = std::max(half_, x - radius); u <= std::min(w_ - 1 - half_, x + radius); ++u) {
          if (!ok[u]) continue;
          long ssd = 0;
          for (const auto& [du, dv] : known_) {
            const auto* a = image_.ptr<std::uint8_t>(y + dv) + 3 * (x + du);
            const auto* b = image_.ptr<std::uint8_t>(v + dv) + 3 * (u + du);
            const int d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
            ssd += d0 * d0 + d1 * d1 + d2 * d2;
            if (ssd >= best) break;
          }
          if (ssd < best) {
            best = ssd;
            at = {u, v};
          }
        }
      }
      if (at.x >= 0) return at;  // found once the window covers the image: source_ is not empty
    }
  }

  cv::Mat image_, filled_, confidence_, source_, stamp_;
  int half_, search_, w_, h_;
  std::priority_queue<Entry> queue_;
  std::vector<std::pair<int, int>> known_, unknown_;
};

}  // namespace

cv::Mat exemplar_inpaint(const cv::Mat& bgr, const cv::Mat& hole_mask, int patch, int search_radius) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::logic_error("exemplar inpaint: the image must be 8-bit BGR, not " +
                           (bgr.empty() ? std::string("empty") : cv::typeToString(bgr.type())));
  if (hole_mask.type() != CV_8UC1 || hole_mask.size() != bgr.size())
    throw std::logic_error(
        "exemplar inpaint: the hole mask must be 8-bit single-channel of the image's size");
  if (patch < 3 || patch % 2 == 0)
    throw std::logic_error("exemplar inpaint: patch must be odd and at least 3, not " +
                           std::to_string(patch));
  if (search_radius < 1)
    throw std::logic_error("exemplar inpaint: search radius must be at least 1 pixel");
  if (cv::countNonZero(hole_mask) == 0) return bgr.clone();
  return Filler(bgr, hole_mask, patch, search_radius).run();
}

}  // namespace doppel::render
