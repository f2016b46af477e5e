// The background behind the source actor for a static camera (DESIGN §4 step 5): per pixel the
// temporal median of its recent samples taken while nobody covered it, and an inpainted fill where
// it was never seen. Kept incrementally: each frame samples and re-medians only its share of the
// rows (CleanPlateOptions::bands), takes the medians only where a frame asks for the plate, and
// redoes the fill only when the never-seen region changed, on the crop around it.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace doppel::render {

enum class PlateFill {
  telea,     // cv::inpaint, INPAINT_TELEA: smooth, a few ms on a downscaled copy (live default)
  exemplar,  // render/exemplar_inpaint.h: continues texture, seconds per fill (quality preset)
};

struct CleanPlateOptions {
  float threshold = 0.5f;  // person probability above which a pixel is the person
  // How far beyond the thresholded mask a pixel still counts as covered (the mask's edge and
  // the actor's shadow), pixels; < 0: 2 % of the image height.
  int dilate_px = -1;
  int history = 11;        // unoccluded samples kept per pixel, 1 to 31
  // Each frame samples and re-medians one in `bands` of the image's 16-row bands (interleaved),
  // so a pixel is sampled every `bands` frames and its history spans history × bands frames. The
  // first frame samples every band.
  int bands = 4;
  PlateFill fill = PlateFill::telea;
  int inpaint_radius = 3;  // TELEA's neighbourhood, pixels of the image the fill runs on
  // The fill runs on a copy downscaled to at most this height, then is upscaled into the
  // never-seen pixels; 0 = full resolution (what the exemplar fill wants for texture).
  int inpaint_height = 360;
  // While the never-seen region keeps changing (someone walking in), it is refilled at most once
  // per this many frames; in between, the pixels still never seen keep the last fill.
  int refill_interval = 4;
  int exemplar_patch = 9;
  int exemplar_search = 40;  // pixels, at the scale the fill runs on
};

class CleanPlate {
 public:
  explicit CleanPlate(CleanPlateOptions options = {});

  // Allocates the frame-sized buffers for frames of `size`, which the first update would do
  // otherwise: at 1080p some 100 MB of fresh pages, 185 ms on the 2-core machine, a stall a live
  // stream's first frame cannot afford. Every update's frame must then be of this size. Calling
  // it again with the same size does nothing; another size is a UsageError.
  void prepare(cv::Size size);

  // Takes the samples of one frame: `frame_bgr` 8-bit BGR; `person_mask` the person's probability
  // (CV_8U, 255 = certain) over `mask_area` of the frame (the whole frame if that is empty), zero
  // elsewhere; or empty when nobody was detected. The first frame fixes the size; a frame or mask
  // of another size or type, or an area outside the frame, is a UsageError.
  void update(const cv::Mat& frame_bgr, const cv::Mat& person_mask, cv::Rect mask_area = {});

  // The current plate, BGR 8-bit: the per-channel median of each pixel's samples (of an even
  // number of samples, one of the two middle values), the fill where it has none. Empty before the
  // first update, black after a prepare(). Valid until the next update. The medians are taken
  // when asked for, where asked for (a frame needs them only where its actor is): plate() brings
  // the whole plate up to date, plate(area) the pixels inside `area` (outside, it may hold older
  // medians).
  const cv::Mat& plate() { return plate(cv::Rect({}, plate_.size())); }
  const cv::Mat& plate(const cv::Rect& area);
  // Replaces the pixels the last update took as covered (occluded()) in `frame`, the frame given
  // to that update or one of its size and type, by the plate; what a live frame shows where its
  // actor was. Costs the medians of the covered area's stale pixels only.
  void replace_occluded(cv::Mat& frame);
  // 8-bit, 255 where the pixel has samples, 0 where the plate is the fill.
  const cv::Mat& seen() const { return seen_; }
  // The pixels the last update took as covered (thresholded, dilated mask), 8-bit 255/0.
  const cv::Mat& occluded() const { return occluded_; }
  // A box holding every covered pixel of the last update (empty if none): what a frame needs
  // to take from the plate.
  const cv::Rect& occluded_area() const { return occluded_area_; }
  int frames() const { return frames_; }

 private:
  void occlusion(const cv::Mat& person_mask, cv::Rect mask_area);
  void sample_band(const cv::Mat& frame, int band);
  void median(int y0, int y1, int x0, int x1);
  void refill();

  CleanPlateOptions options_;
  std::vector<std::pair<int, int>> network_;  // the median's compare-exchanges (min wire, max wire)
  std::vector<std::uint8_t> need_;            // per exchange: 1 = only min, 2 = only max, 3 = both
  std::vector<cv::Mat> ring_;                 // history × (rows × cols × 3), slot planes
  cv::Mat next_;                              // 8-bit: the slot the pixel's next sample goes in
  // Per band and kChunkColumns-wide chunk of it (row-major): 1 where samples came after the
  // chunk's plate pixels were last taken.
  std::vector<std::uint8_t> stale_;
  int chunks_ = 0;                            // per band
  cv::Mat seen_, occluded_, plate_, fill_;
  cv::Rect occluded_area_;
  cv::Mat person_, hole_;                     // scratch, kept to avoid a frame-sized allocation a frame
  // The median network's wires over one region of a band: views of the ring's rows until first
  // written, then of each wire's own band-sized buffer; `spare_` takes an exchange's min before it
  // replaces the wire's. `band_hole_` is the region's never-seen pixels.
  std::vector<cv::Mat> wires_, buffers_;
  cv::Mat spare_, band_hole_;
  int frames_ = 0;
  int last_refill_ = 0;
  bool hole_changed_ = false;
};

}  // namespace doppel::render
