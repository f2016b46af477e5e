// Scores a synthesised video against a reference as the paper does: SSIM, MSE and PSNR per frame
// under the window of acceptance (acceptance_window.h), optionally restricted to the person by
// masks, averaged, and reported as JSON, a Markdown table and a one-screen summary.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "io/source.h"

namespace doppel::eval {

struct FrameScore {
  enum class Status {
    scored,
    unmatched,   // no reference frame in the window (the prediction runs past the reference)
    empty_mask,  // every candidate's mask is empty: nothing to score
  };
  int64_t k = 0;   // prediction frame
  int64_t j = -1;  // matched reference frame (scored only)
  Status status = Status::scored;
  double ssim = 0, mse = 0;
  double psnr = 0;  // +inf when the matched frames are equal (over the mask)
  std::optional<double> lpips;
};

// mean, median (nearest rank), min and max over the scored frames.
struct MetricSummary {
  double mean = 0, median = 0, min = 0, max = 0;
  int64_t count = 0;
};

struct VideoScoreInputs {
  io::Source& pred;
  std::string pred_name;
  io::Source& ref;
  std::string ref_name;
  // One mask per reference frame, non-zero (in any channel) = the person; null: whole frames.
  io::Source* mask = nullptr;
  std::string mask_name;
};

struct VideoScoreOptions {
  int window = 15;      // w; 0 = frame to frame
  bool colour = false;  // SSIM on each BGR channel, averaged, instead of luminance
  // LPIPS of a matched pair (prediction, reference), when a model is given.
  std::function<double(const cv::Mat& pred, const cv::Mat& ref)> lpips;
  // Sees every frame as it is read (the FVD's clips): prediction frames with reference = false.
  std::function<void(const cv::Mat& frame, bool reference)> on_frame;
  // Called after each prediction frame with the number done.
  std::function<void(int64_t done)> progress;
};

struct VideoScoreReport {
  std::string pred, ref, mask;  // mask empty: none
  int window = 0;
  std::string window_rule;  // how the width was chosen, for the reader
  bool colour = false;
  int64_t pred_frames = 0, ref_frames = 0;
  int64_t ref_unused = 0;  // reference frames past every prediction frame's window
  std::vector<FrameScore> frames;
  std::optional<double> fvd;
  // What computed LPIPS / FVD, or why they were not computed.
  std::string lpips_note, fvd_note;

  int64_t count(FrameScore::Status status) const;
  // Over the scored frames; nullopt when none is (or, for LPIPS, when it was not computed).
  std::optional<MetricSummary> ssim() const;
  std::optional<MetricSummary> mse() const;
  std::optional<MetricSummary> psnr() const;  // infinite frames make the mean and max infinite
  std::optional<MetricSummary> lpips() const;

  // Per frame (k, matched j, scores), summaries, counts and settings; infinite PSNR is null.
  nlohmann::json to_json() const;
  // metric | mean | median | min | max, then the settings and counts.
  std::string markdown() const;
  std::string summary() const;
};

// Reads the inputs to their ends. Each prediction frame k is compared with the reference frames
// of candidate_range(k, window, ·); the match is the one of highest SSIM, and MSE, PSNR and LPIPS
// are those of that same reference frame. With masks, each candidate is scored over its own
// (the reference frame's) mask and candidates with an empty mask are skipped. Only the window's
// reference frames are held, each with its SSIM statistics (SsimStats: with the image, about
// 55 MB per 1080p frame on luminance, three times that in colour) so that a candidate costs only the cross term.
// Throws InputError naming the file for empty inputs, frames of different sizes, and a mask
// that is not one frame per reference frame of the reference's size.
VideoScoreReport score_videos(const VideoScoreInputs& inputs, const VideoScoreOptions& options);

}  // namespace doppel::eval
