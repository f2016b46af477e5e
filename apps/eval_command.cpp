// `doppel eval`: the paper's image metrics of a synthesised video against a reference
// (eval/video_scores.h), with LPIPS and FVD when the user supplies their networks.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/exit_codes.h"
#include "apps/learned_metrics.h"
#include "apps/report_file.h"
#include "core/error.h"
#include "eval/acceptance_window.h"
#include "eval/frechet_distance.h"
#include "eval/score_plot.h"
#include "eval/video_scores.h"
#include "io/image_sequence.h"
#include "io/open.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::string pred, ref, mask;
  std::string window = "auto";
  std::string report, markdown, plot;
  std::string lpips_model, i3d_model;
  bool colour = false;
  bool quiet = false;
  ConfigOptions config;
};

// The number of frames of an input: an image sequence's file count, or a decoding pass over a
// file; a pipe or camera cannot say, so --window auto is refused for it.
int64_t length_of(const std::string& spec, const char* flag, const Config& config, bool quiet) {
  if (io::is_sequence_pattern(spec) || io::has_image_extension(spec))
    return io::open_source(spec, config)->info().frame_count;
  const std::string path = spec.rfind("y4m:", 0) == 0 ? spec.substr(4) : spec;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (!fs::exists(path, ec) && spec != "-") io::open_source(spec, config);  // its own "missing" message
    throw UsageError(std::string("--window auto needs the length of ") + flag + " " + spec +
                     ", which a pipe or camera does not tell: give --window N");
  }
  if (!quiet) std::fprintf(stderr, "eval: counting the frames of %s\n", spec.c_str());
  auto source = io::open_source(spec, config);
  int64_t n = 0;
  cv::Mat frame;
  io::FrameMeta meta;
  while (source->read(frame, meta)) ++n;
  return n;
}

int parse_window(const std::string& text) {
  size_t used = 0;
  int w = -1;
  try {
    w = std::stoi(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || w < 0) throw UsageError("--window: \"auto\" or a width ≥ 0, not \"" + text + "\"");
  return w;
}

// --markdown / --plot, or next to --report with its stem.
std::string beside_report(const std::string& given, const std::string& report, const char* extension) {
  if (!given.empty() || report.empty()) return given;
  return fs::path(report).replace_extension(extension).string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw OutputError(path + ": cannot write the Markdown report");
}

void run(const EvalOptions& o) {
  const Config config = o.config.load();
  int window = 0;
  std::string rule;
  if (o.window == "auto") {
    const int64_t p = length_of(o.pred, "--pred", config, o.quiet), r = length_of(o.ref, "--ref", config, o.quiet);
    window = eval::acceptance_window(p, r);
    rule = "auto: max(15, 2*|" + std::to_string(p) + " - " + std::to_string(r) + "|)";
  } else {
    window = parse_window(o.window);
    rule = window == 0 ? "--window 0: frame to frame" : "--window " + o.window;
  }

  auto pred = io::open_source(o.pred, config);
  auto ref = io::open_source(o.ref, config);
  std::unique_ptr<io::Source> mask = o.mask.empty() ? nullptr : io::open_source(o.mask, config);
  const detect::Backend backend =
      detect::parse_backend(config.get_choice("detect.backend", {"auto", "onnxruntime", "opencv"}));
  const int threads = int(config.get_int("detect.threads", 1, 64));

  std::optional<LpipsModel> lpips;
  std::optional<FvdFeatures> fvd;
  eval::VideoScoreOptions options;
  options.window = window;
  options.colour = o.colour;
  if (!o.lpips_model.empty()) {
    lpips.emplace(o.lpips_model, backend, threads, cv::Size(pred->info().width, pred->info().height));
    options.lpips = [&](const cv::Mat& a, const cv::Mat& b) { return lpips->distance(a, b); };
  }
  if (!o.i3d_model.empty()) {
    fvd.emplace(o.i3d_model, backend, threads);
    options.on_frame = [&](const cv::Mat& frame, bool reference) { fvd->add(frame, reference); };
  }
  const int64_t total = pred->info().frame_count;
  auto last = std::chrono::steady_clock::now();
  options.progress = [&](int64_t done) {
    const auto now = std::chrono::steady_clock::now();
    if (o.quiet || now - last < std::chrono::seconds(1)) return;
    last = now;
    if (total > 0)
      std::fprintf(stderr, "eval: %lld/%lld frames scored\n", (long long)done, (long long)total);
    else
      std::fprintf(stderr, "eval: %lld frames scored\n", (long long)done);
  };

  eval::VideoScoreInputs inputs{*pred, o.pred, *ref, o.ref, mask.get(), o.mask};
  eval::VideoScoreReport report = eval::score_videos(inputs, options);
  report.window_rule = rule;
  report.lpips_note = lpips ? "model " + o.lpips_model + " at " + std::to_string(lpips->input_size().width) + "×" +
                                  std::to_string(lpips->input_size().height) + ", whole frames"
                            : "not computed (no --lpips-model: no LPIPS weights ship with doppel)";
  if (!fvd) {
    report.fvd_note = "not computed (no --i3d-model: no I3D weights ship with doppel)";
  } else if (fvd->features(false).size() < 2 || fvd->features(true).size() < 2) {
    report.fvd_note = "not computed: needs at least 2 clips of " + std::to_string(fvd->clip_length()) +
                      " frames per video (prediction " + std::to_string(fvd->features(false).size()) +
                      ", reference " + std::to_string(fvd->features(true).size()) + ")";
  } else {
    report.fvd = eval::frechet_distance(fvd->features(false), fvd->features(true));
    report.fvd_note = "model " + fvd->describe() + "; " + std::to_string(fvd->features(false).size()) + " and " +
                      std::to_string(fvd->features(true).size()) + " clips";
  }

  if (!o.quiet) std::fprintf(stderr, "%s", report.summary().c_str());
  if (!o.report.empty()) write_report(o.report, report.to_json());
  if (const std::string md = beside_report(o.markdown, o.report, ".md"); !md.empty()) write_text(md, report.markdown());
  if (const std::string png = beside_report(o.plot, o.report, ".png"); !png.empty()) {
    bool written = false;
    try {
      written = cv::imwrite(png, eval::score_plot(report));
    } catch (const cv::Exception&) {
    }
    if (!written) throw OutputError(png + ": cannot write the plot (a .png path in an existing folder)");
  }
}

}  // namespace

void add_eval_command(CLI::App& root) {
  auto opts = std::make_shared<EvalOptions>();
  auto* cmd = root.add_subcommand(
      "eval", "Score a synthesised video against a reference: SSIM, MSE, PSNR per frame under the paper's "
              "window of acceptance (LPIPS, FVD with your models)");
  cmd->add_option("--pred", opts->pred, "The synthesised video (video file, y4m, image sequence; see below)")
      ->required();
  cmd->add_option("--ref", opts->ref, "The reference (real) video, same frame size")->required();
  cmd->add_option("--mask", opts->mask,
                  "Person masks of the reference: a video or image sequence with one frame per reference frame, "
                  "of its size; non-zero (any channel) = the person, scored; use a lossless format");
  cmd->add_option("--window", opts->window,
                  "Width w of the window of acceptance: auto = max(15, 2*|len(pred) - len(ref)|) (needs "
                  "both lengths: not for pipes), N, or 0 = frame to frame")
      ->capture_default_str();
  cmd->add_flag("--color,--colour", opts->colour, "SSIM on each colour channel, averaged, instead of luminance");
  cmd->add_option("--report", opts->report,
                  "Write per-frame scores, summaries, counts and settings as JSON (and, unless --markdown / "
                  "--plot say otherwise, <stem>.md and <stem>.png next to it)");
  cmd->add_option("--markdown", opts->markdown, "Write the table metric | mean | median | min | max and the settings");
  cmd->add_option("--plot", opts->plot, "Write a PNG plot of the per-frame SSIM and PSNR");
  cmd->add_option("--lpips-model", opts->lpips_model,
                  "LPIPS network as ONNX (none ships with doppel): two inputs 1x3xHxW, RGB in [-1, 1], "
                  "prediction first, one output holding the distance");
  cmd->add_option("--i3d-model", opts->i3d_model,
                  "I3D network as ONNX for FVD (none ships with doppel): one input 1x3xTxHxW or 1xTxHxWx3, "
                  "RGB in [-1, 1]; its first output is the clip's feature vector");
  cmd->add_flag("-q,--quiet", opts->quiet, "No progress and no summary on stderr");
  opts->config.add_to(*cmd);
  cmd->footer(
      "Window of acceptance (Gomes et al.): prediction frame k is compared with the reference frames\n"
      "j in [k - floor(w/2), k + floor(w/2)] that exist; its match is the one of highest SSIM, and the\n"
      "MSE, PSNR and LPIPS reported for k are those of that same frame j. Prediction frames with no\n"
      "reference frame in reach are counted as unmatched (with w = 0: those past the shorter video), as\n"
      "are reference frames past every window; neither enters the averages.\n"
      "SSIM: Wang et al. 2004, Gaussian 11x11, sigma 1.5, K1 0.01, K2 0.03, L 255, on BT.601 luminance\n"
      "(--color: per channel). MSE on 0-255 intensities over the three channels; PSNR = 10 log10(255^2 /\n"
      "MSE), infinite for equal frames (null in the JSON). The frames of --pred and --ref must be the\n"
      "same size.\n"
      "Masks: each candidate j is scored over reference frame j's mask; candidates with an empty mask are\n"
      "skipped, and a prediction frame with no other candidate is reported as unscored (empty mask) and\n"
      "left out of the averages. LPIPS always sees whole frames.\n"
      "LPIPS and FVD: no weights for them ship with doppel, so without --lpips-model / --i3d-model they\n"
      "are reported as not computed (null). Models are run by [detect] backend and threads. LPIPS frames\n"
      "are resized to the model's fixed H x W, or taken at their size if it is dynamic. FVD cuts each\n"
      "video into clips of T frames (stride T, a last partial clip left out; dynamic T, H, W: 16, 224,\n"
      "224), and reports the Frechet distance (squared, as FID/FVD) between the Gaussians of the two\n"
      "videos' clip features; it needs at least 2 clips per video.\n"
      "Memory and time: only the window's reference frames are held, each with its SSIM statistics\n"
      "(about 55 MB per 1080p frame, three times that with --color); a candidate costs one Gaussian\n"
      "blur. Progress goes to stderr every second, then a summary.\n\n" +
      io::source_spec_help() + "\n" + exit_codes_help());
  cmd->callback([opts] { run(*opts); });
}

}  // namespace doppel::apps
