#include "render/clean_plate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "core/error.h"
#include "render/exemplar_inpaint.h"

namespace doppel::render {
namespace {

constexpr int kBandRows = 16;
constexpr int kChunkColumns = 64;  // the width in which a band's medians go stale and are retaken

std::string size_of(cv::Size s) { return std::to_string(s.width) + "×" + std::to_string(s.height); }
std::string size_of(const cv::Mat& m) { return size_of(m.size()); }

// Batcher's odd–even merge sort on n wires (ascending: the min goes to the lower wire), pruned
// to the exchanges the middle wire depends on; `need` says which outputs of each are used.
void median_network(int n, std::vector<std::pair<int, int>>& network, std::vector<std::uint8_t>& need) {
  std::vector<std::pair<int, int>> all;
  for (int p = 1; p < n; p *= 2)
    for (int k = p; k >= 1; k /= 2)
      for (int j = k % p; j + k < n; j += 2 * k)
        for (int i = 0; i < std::min(k, n - j - k); ++i)
          if ((i + j) / (2 * p) == (i + j + k) / (2 * p)) all.emplace_back(i + j, i + j + k);
  std::vector<bool> needed(n, false);
  needed[n / 2] = true;
  network.clear();
  need.clear();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    const auto [lo, hi] = *it;
    const std::uint8_t use = (needed[lo] ? 1 : 0) | (needed[hi] ? 2 : 0);
    if (!use) continue;
    network.push_back(*it);
    need.push_back(use);
    needed[lo] = needed[hi] = true;
  }
  std::reverse(network.begin(), network.end());
  std::reverse(need.begin(), need.end());
}

}  // namespace

CleanPlate::CleanPlate(CleanPlateOptions options) : options_(options) {
  if (options_.history < 1 || options_.history > 31)
    throw std::logic_error("clean plate: history must be 1 to 31 samples, not " +
                           std::to_string(options_.history));
  if (options_.bands < 1) throw std::logic_error("clean plate: bands must be at least 1");
  if (options_.refill_interval < 1)
    throw std::logic_error("clean plate: refill interval must be at least 1 frame");
  if (options_.inpaint_radius < 1)
    throw std::logic_error("clean plate: inpaint radius must be at least 1 pixel");
  if (options_.inpaint_height < 0)
    throw std::logic_error("clean plate: inpaint height must be 0 (full) or positive");
  median_network(options_.history, network_, need_);
}

void CleanPlate::prepare(cv::Size size) {
  if (size.width < 1 || size.height < 1)
    throw std::logic_error("clean plate: frames of " + size_of(size) + " pixels cannot be sampled");
  if (!plate_.empty()) {
    if (size != plate_.size())
      throw std::logic_error("clean plate: prepared for frames of " + size_of(plate_) + ", not " +
                             size_of(size));
    return;
  }
  const int h = options_.history;
  ring_.resize(h);
  for (int s = 0; s < h; ++s)  // …, 255, 0, 255, 0 ending with 0 in the last slot: see sample_band
    ring_[s] = cv::Mat(size.height, size.width, CV_8UC3, cv::Scalar::all((h - 1 - s) % 2 ? 255 : 0));
  next_ = cv::Mat::zeros(size, CV_8UC1);
  seen_ = cv::Mat::zeros(size, CV_8UC1);
  plate_ = cv::Mat::zeros(size, CV_8UC3);
  fill_ = cv::Mat::zeros(size, CV_8UC3);
  wires_.assign(h, cv::Mat());
  buffers_.resize(h);
  for (cv::Mat& buffer : buffers_) buffer.create(kBandRows, size.width, CV_8UC3);
  spare_.create(kBandRows, size.width, CV_8UC3);
  band_hole_.create(kBandRows, size.width, CV_8UC1);
  chunks_ = (size.width + kChunkColumns - 1) / kChunkColumns;
  stale_.assign(static_cast<size_t>((size.height + kBandRows - 1) / kBandRows) * chunks_, 0);
  occluded_ = cv::Mat::zeros(size, CV_8UC1);
  person_ = cv::Mat::zeros(size, CV_8UC1);
  hole_.create(size, CV_8UC1);
}

void CleanPlate::update(const cv::Mat& frame_bgr, const cv::Mat& person_mask, cv::Rect mask_area) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3)
    throw std::logic_error(
        "clean plate: frame " + std::to_string(frames_) + " must be 8-bit BGR, not " +
        (frame_bgr.empty() ? std::string("empty") : cv::typeToString(frame_bgr.type())));
  if (!plate_.empty() && frame_bgr.size() != plate_.size())
    throw std::logic_error("clean plate: frame " + std::to_string(frames_) + " is " +
                           size_of(frame_bgr) + ", the stream's frames are " + size_of(plate_));
  const cv::Rect frame_area({}, frame_bgr.size());
  if (mask_area.empty()) mask_area = frame_area;
  if (!person_mask.empty() && (person_mask.type() != CV_8UC1 || person_mask.size() != mask_area.size() ||
                               (mask_area & frame_area) != mask_area))
    throw std::logic_error("clean plate: person mask of frame " + std::to_string(frames_) +
                           " must be CV_8U " + size_of(mask_area.size()) + " inside the frame's " +
                           size_of(frame_bgr) + ", not " + cv::typeToString(person_mask.type()) +
                           " " + size_of(person_mask) + " at " + std::to_string(mask_area.x) + "," +
                           std::to_string(mask_area.y));

  if (plate_.empty()) prepare(frame_bgr.size());
  occlusion(person_mask, mask_area);

  const int band_count = (frame_bgr.rows + kBandRows - 1) / kBandRows;
  for (int b = 0; b < band_count; ++b) {
    if (frames_ > 0 && b % options_.bands != frames_ % options_.bands) continue;
    sample_band(frame_bgr, b);
  }
  if (hole_changed_ && (frames_ == 0 || frames_ - last_refill_ >= options_.refill_interval)) {
    refill();
    last_refill_ = frames_;
    hole_changed_ = false;
  }
  ++frames_;
}

void CleanPlate::occlusion(const cv::Mat& person_mask, cv::Rect mask_area) {
  // Zero outside the last area already: only that needs clearing.
  occluded_(occluded_area_).setTo(0);
  occluded_area_ = {};
  if (person_mask.empty()) return;
  // The threshold as a byte: probability p is stored as p·255 rounded.
  const double threshold = options_.threshold * 255.0 - 0.5;
  cv::Mat person = person_(mask_area);
  cv::compare(person_mask, threshold, person, cv::CMP_GT);
  const cv::Rect box = cv::boundingRect(person) + mask_area.tl();
  if (box.empty()) {
    person.setTo(0);
    return;
  }
  const int r = options_.dilate_px >= 0 ? options_.dilate_px : (seen_.rows * 2 + 50) / 100;
  // A square structuring element: separable, so its cost does not grow with r², and for a
  // margin around a person its corners do no harm. It reads the frame-sized scratch `person_`,
  // zero outside the mask's area, so the margin may reach beyond that area.
  const cv::Rect grown = (box + cv::Point(-r, -r) + cv::Size(2 * r, 2 * r)) & cv::Rect({}, seen_.size());
  cv::dilate(person_(grown), occluded_(grown), cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}),
             {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  occluded_area_ = grown;
  person.setTo(0);  // the scratch is zero again outside any area
}

// Each pixel's samples go round its ring of `history` slots. Before a ring is full its unused
// slots (the last ones) still hold the initial values, alternating 255 and 0 and ending with 0:
// as many below as above every sample, or one more below, so the ring's sorted element at
// history / 2 is a middle sample of those taken, and no per-pixel count is needed.
void CleanPlate::sample_band(const cv::Mat& frame, int band) {
  const auto h = static_cast<std::uint8_t>(options_.history);
  std::uint8_t* stale = &stale_[static_cast<size_t>(band) * chunks_];
  std::uint8_t* slots[32];
  for (int y = band * kBandRows; y < std::min(frame.rows, (band + 1) * kBandRows); ++y) {
    const std::uint8_t* in = frame.ptr<std::uint8_t>(y);
    const std::uint8_t* occ = occluded_.ptr<std::uint8_t>(y);
    std::uint8_t* next = next_.ptr<std::uint8_t>(y);
    std::uint8_t* seen = seen_.ptr<std::uint8_t>(y);
    for (int s = 0; s < h; ++s) slots[s] = ring_[s].ptr<std::uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      if (occ[x]) continue;
      std::uint8_t* slot = slots[next[x]] + 3 * x;
      slot[0] = in[3 * x];
      slot[1] = in[3 * x + 1];
      slot[2] = in[3 * x + 2];
      next[x] = next[x] + 1 == h ? 0 : next[x] + 1;
      if (!seen[x]) {
        seen[x] = 255;
        hole_changed_ = true;
      }
      stale[x / kChunkColumns] = 1;
    }
  }
}

const cv::Mat& CleanPlate::plate(const cv::Rect& area) {
  const cv::Rect inside = area & cv::Rect({}, plate_.size());
  if (inside.empty()) return plate_;
  const int c0 = inside.x / kChunkColumns, c1 = (inside.br().x - 1) / kChunkColumns;
  for (int b = inside.y / kBandRows; b <= (inside.br().y - 1) / kBandRows; ++b) {
    std::uint8_t* stale = &stale_[static_cast<size_t>(b) * chunks_];
    // Each run of stale chunks in one pass of the network.
    for (int c = c0; c <= c1;) {
      if (!stale[c]) {
        ++c;
        continue;
      }
      const int first = c;
      for (; c <= c1 && stale[c]; ++c) stale[c] = 0;
      median(b * kBandRows, std::min(plate_.rows, (b + 1) * kBandRows), first * kChunkColumns,
             std::min(plate_.cols, c * kChunkColumns));
    }
  }
  return plate_;
}

void CleanPlate::replace_occluded(cv::Mat& frame) {
  if (frame.type() != CV_8UC3 || frame.size() != plate_.size())
    throw std::logic_error("clean plate: the frame to replace the actor in must be 8-bit BGR " +
                           size_of(plate_) + " like the updates', not " +
                           (frame.empty() ? std::string("empty")
                                          : cv::typeToString(frame.type()) + " " + size_of(frame)));
  if (occluded_area_.empty()) return;
  plate(occluded_area_);
  cv::Mat inside = frame(occluded_area_);
  plate_(occluded_area_).copyTo(inside, occluded_(occluded_area_));
}

// The per-channel median of the region's rings, by the pruned sorting network run on whole rows of
// bytes at once (OpenCV's vectorised min/max), reading the ring in place; then the fill where the
// pixel was never seen.
void CleanPlate::median(int y0, int y1, int x0, int x1) {
  const cv::Rect region(x0, y0, x1 - x0, y1 - y0), local({}, region.size());
  for (int s = 0; s < options_.history; ++s) wires_[s] = ring_[s](region);
  for (std::size_t i = 0; i < network_.size(); ++i) {
    const auto [lo, hi] = network_[i];
    // Outputs are views of the band-sized buffers, of the region's size: written in place.
    if (need_[i] & 1) {
      cv::Mat out = (need_[i] & 2 ? spare_ : buffers_[lo])(local);
      cv::min(wires_[lo], wires_[hi], out);
    }
    if (need_[i] & 2) {
      cv::Mat out = buffers_[hi](local);
      cv::max(wires_[lo], wires_[hi], out);
      wires_[hi] = out;
    }
    if (need_[i] == 3) std::swap(buffers_[lo], spare_);
    if (need_[i] & 1) wires_[lo] = buffers_[lo](local);
  }
  cv::Mat out = plate_(region), hole = band_hole_(local);
  wires_[options_.history / 2].copyTo(out);
  cv::compare(seen_(region), 0, hole, cv::CMP_EQ);
  fill_(region).copyTo(out, hole);
}

// Fills the never-seen pixels from the seen ones around them, on a crop downscaled to
// inpaint_height.
void CleanPlate::refill() {
  cv::compare(seen_, 0, hole_, cv::CMP_EQ);
  const cv::Rect box = cv::boundingRect(hole_);
  if (box.empty()) return;
  if (cv::countNonZero(seen_) == 0) {
    fill_.setTo(0);
    plate_.setTo(0);
    return;
  }
  const double scale =
      options_.inpaint_height > 0 ? std::min(1.0, double(options_.inpaint_height) / plate_.rows) : 1.0;
  // The seen pixels the fill may read: TELEA's radius, the exemplar search window and patch.
  const int context = options_.fill == PlateFill::exemplar ? options_.exemplar_search + options_.exemplar_patch
                                                           : options_.inpaint_radius + 2;
  const int margin = static_cast<int>(std::ceil((context + 1) / scale));
  const cv::Rect roi = (box + cv::Point(-margin, -margin) + cv::Size(2 * margin, 2 * margin)) & cv::Rect({}, plate_.size());
  plate(roi);  // the fill reads the seen pixels' medians
  cv::Mat image = plate_(roi), mask = hole_(roi);
  if (scale < 1) {
    const cv::Size small(std::max(1, int(roi.width * scale + 0.5)), std::max(1, int(roi.height * scale + 0.5)));
    cv::resize(plate_(roi), image, small, 0, 0, cv::INTER_AREA);
    cv::resize(hole_(roi), mask, small, 0, 0, cv::INTER_AREA);
    mask = mask > 0;  // a small pixel with any never-seen part is filled too
  }
  cv::Mat filled;
  if (options_.fill == PlateFill::exemplar) {
    // A frame covered almost wholly leaves no patch to copy from: TELEA still fills it, and the
    // stream goes on.
    try {
      filled = exemplar_inpaint(image, mask, options_.exemplar_patch, options_.exemplar_search);
    } catch (const UsageError&) {
      cv::inpaint(image, mask, filled, options_.inpaint_radius, cv::INPAINT_TELEA);
    }
  } else {
    cv::inpaint(image, mask, filled, options_.inpaint_radius, cv::INPAINT_TELEA);
  }
  cv::Mat out = fill_(roi);
  if (scale < 1)
    cv::resize(filled, out, roi.size(), 0, 0, cv::INTER_LINEAR);
  else
    filled.copyTo(out);
  out.copyTo(plate_(roi), hole_(roi));
}

}  // namespace doppel::render
