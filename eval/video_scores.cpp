#include "eval/video_scores.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "core/error.h"
#include "core/percentile.h"
#include "eval/acceptance_window.h"
#include "eval/image_metrics.h"
#include "eval/statistics.h"

namespace doppel::eval {
namespace {

std::string size_text(int width, int height) { return std::to_string(width) + "×" + std::to_string(height); }

struct RefFrame {
  int64_t j = 0;
  cv::Mat bgr;
  cv::Mat mask;  // empty: whole frame
  bool empty_mask = false;
  SsimStats stats;
};

// Reads the reference (and its masks, in step) one frame at a time.
class ReferenceReader {
 public:
  ReferenceReader(const VideoScoreInputs& in, const VideoScoreOptions& options) : in_(in), options_(options) {}

  // The next frame, with its SSIM statistics if `scoring`; false at the end of the reference.
  // `f`'s buffers are reused: a frame's first touch of fresh memory costs more than scoring it.
  bool read(RefFrame& f, bool scoring) {
    if (done_) return false;
    io::FrameMeta meta;
    f.empty_mask = false;
    if (!in_.ref.read(f.bgr, meta)) {
      done_ = true;
      check_mask_ends();
      return false;
    }
    f.j = next_++;
    if (options_.on_frame) options_.on_frame(f.bgr, true);
    if (in_.mask) read_mask(f);
    if (scoring && !f.empty_mask) ssim_stats(f.bgr, options_.colour, f.stats);
    return true;
  }
  bool done() const { return done_; }
  int64_t next() const { return next_; }

 private:
  void read_mask(RefFrame& f) {
    cv::Mat& m = mask_;
    io::FrameMeta meta;
    if (!in_.mask->read(m, meta))
      throw InputError(in_.mask_name + ": ends at frame " + std::to_string(f.j) + ", but " + in_.ref_name +
                       " has more frames (one mask per reference frame)");
    if (m.size() != f.bgr.size())
      throw InputError(in_.mask_name + ": frame " + std::to_string(f.j) + " is " + size_text(m.cols, m.rows) +
                       ", but " + in_.ref_name + " is " + size_text(f.bgr.cols, f.bgr.rows));
    cv::inRange(m, cv::Scalar::all(0), cv::Scalar::all(0), black_);
    cv::bitwise_not(black_, f.mask);
    f.empty_mask = cv::countNonZero(f.mask) == 0;
  }

  void check_mask_ends() {
    if (!in_.mask) return;
    cv::Mat m;
    io::FrameMeta meta;
    if (in_.mask->read(m, meta))
      throw InputError(in_.mask_name + ": has more frames than the " + std::to_string(next_) + " of " +
                       in_.ref_name + " (one mask per reference frame)");
  }

  const VideoScoreInputs& in_;
  const VideoScoreOptions& options_;
  cv::Mat mask_, black_;
  int64_t next_ = 0;
  bool done_ = false;
};

// Compares prediction frame k with the candidates in the ring and fills its score.
// `stats` is a buffer for the prediction's SSIM statistics.
FrameScore score_frame(int64_t k, const cv::Mat& pred, const std::deque<RefFrame>& ring,
                       const VideoScoreOptions& options, SsimStats& stats) {
  FrameScore s;
  s.k = k;
  if (ring.empty()) {
    s.status = FrameScore::Status::unmatched;
    return s;
  }
  s.status = FrameScore::Status::empty_mask;
  const RefFrame* best = nullptr;
  bool have_stats = false;
  for (const RefFrame& f : ring) {
    if (f.empty_mask) continue;
    if (!have_stats) ssim_stats(pred, options.colour, stats);
    have_stats = true;
    const double v = ssim(stats, f.stats, f.mask);
    if (!best || v > s.ssim) {
      best = &f;
      s.ssim = v;
    }
  }
  if (!best) return s;
  s.status = FrameScore::Status::scored;
  s.j = best->j;
  s.mse = mse(pred, best->bgr, best->mask);
  s.psnr = s.mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / s.mse);
  if (options.lpips) s.lpips = options.lpips(pred, best->bgr);
  return s;
}

std::optional<MetricSummary> summarise(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  MetricSummary m;
  m.mean = mean(v);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  m.median = percentile(sorted, 0.5);
  m.min = *std::min_element(v.begin(), v.end());
  m.max = max(v);
  m.count = int64_t(v.size());
  return m;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const std::optional<MetricSummary>& m) {
  if (!m) return nullptr;
  return {{"mean", number(m->mean)}, {"median", number(m->median)}, {"min", number(m->min)},
          {"max", number(m->max)}, {"frames", m->count}};
}

std::string format(double v, const char* spec) {
  if (std::isinf(v)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, spec, v);
  return buf;
}

const char* status_name(FrameScore::Status s) {
  switch (s) {
    case FrameScore::Status::scored: return "scored";
    case FrameScore::Status::unmatched: return "unmatched";
    case FrameScore::Status::empty_mask: return "empty mask";
  }
  return "";
}

std::string ssim_setting(bool colour) {
  return std::string("Wang et al. 2004: Gaussian 11x11, sigma 1.5, K1 0.01, K2 0.03, L 255, ") +
         (colour ? "on each BGR channel, averaged" : "on luminance (BT.601)");
}

constexpr const char* match_setting =
    "prediction frame k is compared with reference frames k - floor(w/2) .. k + floor(w/2) (w = 0: frame k); "
    "the match is the one of highest SSIM, and MSE, PSNR and LPIPS are those of that same reference frame";

}  // namespace

VideoScoreReport score_videos(const VideoScoreInputs& in, const VideoScoreOptions& options) {
  const VideoInfo& pi = in.pred.info();
  const VideoInfo& ri = in.ref.info();
  if (pi.width != ri.width || pi.height != ri.height)
    throw InputError(in.pred_name + " is " + size_text(pi.width, pi.height) + " but " + in.ref_name + " is " +
                     size_text(ri.width, ri.height) + ": the frames must be the same size");
  if (options.window < 0) throw UsageError("--window: must be ≥ 0, not " + std::to_string(options.window));

  VideoScoreReport report;
  report.pred = in.pred_name;
  report.ref = in.ref_name;
  report.mask = in.mask ? in.mask_name : "";
  report.window = options.window;
  report.colour = options.colour;

  ReferenceReader refs(in, options);
  std::deque<RefFrame> ring;
  std::vector<RefFrame> spare;  // frames that left the window, their buffers kept for reuse
  const auto leave = [&](int64_t first) {
    while (!ring.empty() && ring.front().j < first) {
      spare.push_back(std::move(ring.front()));
      ring.pop_front();
    }
  };
  cv::Mat pred;
  SsimStats pred_stats;
  for (int64_t k = 0;; ++k) {
    io::FrameMeta meta;
    if (!in.pred.read(pred, meta)) break;
    if (options.on_frame) options.on_frame(pred, false);
    const CandidateRange want = candidate_range(k, options.window, -1);
    while (!refs.done() && refs.next() <= want.last) {
      RefFrame f;
      if (!spare.empty()) {
        f = std::move(spare.back());
        spare.pop_back();
      }
      if (refs.read(f, true)) ring.push_back(std::move(f));
      leave(want.first);
    }
    leave(want.first);
    report.frames.push_back(score_frame(k, pred, ring, options, pred_stats));
    if (options.progress) options.progress(k + 1);
  }
  ring.clear();
  // The rest of the reference still counts: its length, its masks, the FVD's clips.
  RefFrame rest;
  while (refs.read(rest, false)) {
  }
  report.pred_frames = int64_t(report.frames.size());
  report.ref_frames = refs.next();
  if (report.pred_frames == 0) throw InputError(in.pred_name + ": no frames");
  if (report.ref_frames == 0) throw InputError(in.ref_name + ": no frames");
  report.ref_unused = std::max<int64_t>(0, report.ref_frames - (report.pred_frames + options.window / 2));
  return report;
}

int64_t VideoScoreReport::count(FrameScore::Status status) const {
  return std::count_if(frames.begin(), frames.end(), [&](const FrameScore& f) { return f.status == status; });
}

namespace {
template <class Get>
std::vector<double> scored_values(const std::vector<FrameScore>& frames, Get get) {
  std::vector<double> v;
  for (const FrameScore& f : frames)
    if (f.status == FrameScore::Status::scored) v.push_back(get(f));
  return v;
}
}  // namespace

std::optional<MetricSummary> VideoScoreReport::ssim() const {
  return summarise(scored_values(frames, [](const FrameScore& f) { return f.ssim; }));
}
std::optional<MetricSummary> VideoScoreReport::mse() const {
  return summarise(scored_values(frames, [](const FrameScore& f) { return f.mse; }));
}
std::optional<MetricSummary> VideoScoreReport::psnr() const {
  return summarise(scored_values(frames, [](const FrameScore& f) { return f.psnr; }));
}
std::optional<MetricSummary> VideoScoreReport::lpips() const {
  std::vector<double> v;
  for (const FrameScore& f : frames)
    if (f.status == FrameScore::Status::scored && f.lpips) v.push_back(*f.lpips);
  return summarise(v);
}

nlohmann::json VideoScoreReport::to_json() const {
  nlohmann::json per_frame = nlohmann::json::array();
  for (const FrameScore& f : frames) {
    nlohmann::json j = {{"k", f.k}, {"status", status_name(f.status)}};
    if (f.status == FrameScore::Status::scored) {
      j["j"] = f.j;
      j["ssim"] = f.ssim;
      j["mse"] = f.mse;
      j["psnr"] = number(f.psnr);
      if (f.lpips) j["lpips"] = *f.lpips;
    }
    per_frame.push_back(std::move(j));
  }
  return {
      {"pred", pred},
      {"ref", ref},
      {"mask", mask.empty() ? nlohmann::json(nullptr) : nlohmann::json(mask)},
      {"settings",
       {{"window", window},
        {"window_rule", window_rule},
        {"match", match_setting},
        {"ssim", ssim_setting(colour)},
        {"mse", "mean squared error on 0-255 intensities over the three channels"},
        {"psnr", "10 log10(255^2 / MSE) dB; null when the matched frames are equal (infinite)"},
        {"mask", mask.empty() ? "none: whole frames"
                              : "scored over the matched reference frame's mask (non-zero = person); "
                                "LPIPS sees whole frames"},
        {"median", "nearest rank"}}},
      {"counts",
       {{"pred_frames", pred_frames},
        {"ref_frames", ref_frames},
        {"scored", count(FrameScore::Status::scored)},
        {"unmatched", count(FrameScore::Status::unmatched)},
        {"empty_mask", count(FrameScore::Status::empty_mask)},
        {"ref_unused", ref_unused}}},
      {"metrics",
       {{"ssim", eval::to_json(ssim())},
        {"mse", eval::to_json(mse())},
        {"psnr", eval::to_json(psnr())},
        {"lpips", eval::to_json(lpips())},
        {"fvd", fvd ? nlohmann::json(*fvd) : nlohmann::json(nullptr)}}},
      {"notes", {{"lpips", lpips_note}, {"fvd", fvd_note}}},
      {"frames", per_frame},
  };
}

std::string VideoScoreReport::markdown() const {
  std::string md = "# " + pred + " vs " + ref + "\n\n| metric | mean | median | min | max |\n|---|---|---|---|---|\n";
  const auto row = [&](const char* name, const std::optional<MetricSummary>& m, const char* spec,
                       const std::string& absent) {
    md += std::string("| ") + name + " | ";
    md += m ? format(m->mean, spec) + " | " + format(m->median, spec) + " | " + format(m->min, spec) + " | " +
                  format(m->max, spec) + " |\n"
            : absent + " | | | |\n";
  };
  row("SSIM", ssim(), "%.4f", "no frame scored");
  row("MSE", mse(), "%.2f", "no frame scored");
  row("PSNR (dB)", psnr(), "%.2f", "no frame scored");
  row("LPIPS", lpips(), "%.4f", lpips_note);
  md += "\nFVD: " + (fvd ? format(*fvd, "%.2f") + " (" + fvd_note + ")" : fvd_note) + "\n\n";
  md += "- window: w = " + std::to_string(window) + " (" + window_rule + ")\n";
  md += std::string("- matching: ") + match_setting + "\n";
  md += "- SSIM: " + ssim_setting(colour) + "\n";
  md += "- MSE on 0-255 intensities; PSNR = 10 log10(255^2 / MSE), inf for equal frames\n";
  md += "- mask: " + (mask.empty() ? std::string("none (whole frames)") : mask + " (the matched reference frame's)") + "\n";
  md += "- frames: " + std::to_string(pred_frames) + " predicted, " + std::to_string(ref_frames) + " reference; " +
        std::to_string(count(FrameScore::Status::scored)) + " scored, " +
        std::to_string(count(FrameScore::Status::unmatched)) + " unmatched, " +
        std::to_string(count(FrameScore::Status::empty_mask)) + " with an empty mask; " + std::to_string(ref_unused) +
        " reference frames past every window\n";
  return md;
}

std::string VideoScoreReport::summary() const {
  std::string s = "eval: " + pred + " (" + std::to_string(pred_frames) + " frames) vs " + ref + " (" +
                  std::to_string(ref_frames) + " frames), window " + std::to_string(window) + " (" + window_rule +
                  "), SSIM on " + (colour ? "colour" : "luminance") +
                  (mask.empty() ? std::string() : ", masked by " + mask) + "\n";
  s += "  scored " + std::to_string(count(FrameScore::Status::scored)) + ", unmatched " +
       std::to_string(count(FrameScore::Status::unmatched)) + ", empty mask " +
       std::to_string(count(FrameScore::Status::empty_mask)) + "; reference frames past every window " +
       std::to_string(ref_unused) + "\n";
  const auto line = [&](const char* name, const std::optional<MetricSummary>& m, const char* spec) {
    s += std::string("  ") + name + "  ";
    s += m ? "mean " + format(m->mean, spec) + "  median " + format(m->median, spec) + "  min " +
                 format(m->min, spec) + "  max " + format(m->max, spec) + "\n"
           : "no frame scored\n";
  };
  line("SSIM   ", ssim(), "%.4f");
  line("MSE    ", mse(), "%.2f");
  line("PSNR dB", psnr(), "%.2f");
  if (const auto l = lpips()) {
    line("LPIPS  ", l, "%.4f");
  } else {
    s += "  LPIPS: " + lpips_note + "\n";
  }
  s += "  FVD: " + (fvd ? format(*fvd, "%.2f") + " (" + fvd_note + ")" : fvd_note) + "\n";
  s += "  (MSE, PSNR and LPIPS are those of each frame's best-SSIM match)\n";
  return s;
}

}  // namespace doppel::eval
