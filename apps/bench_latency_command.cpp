// `doppel bench-latency`: does this machine run this configuration live? A recorded input is played
// as a camera would deliver it (paced, looped, dropping a frame that finds the pipeline full)
// through the whole pipeline, once per lookahead; each run's drops, latency and stage times are
// reported, with a verdict.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/exit_codes.h"
#include "apps/interruptible_run.h"
#include "apps/latency_histogram.h"
#include "apps/report_file.h"
#include "apps/run_sampler.h"
#include "apps/run_setup.h"
#include "core/error.h"
#include "io/looping_source.h"
#include "io/open.h"
#include "io/video_file_source.h"
#include "solver/retarget_stage.h"
#include "stream/pipeline.h"

namespace doppel::apps {

namespace {

namespace fs = std::filesystem;

// A run is live when it lost no frame and its output kept this fraction of the offered rate.
constexpr double kLiveFraction = 0.98;

struct BenchOptions {
  std::string input, target, output = "null", report, trace;
  double fps = 0;  // 0: the input's own rate
  double seconds = 60;
  double sample_every = 0;  // seconds; 0: no samples during the runs
  std::vector<int> lookaheads;
  bool quiet = false;
  ConfigOptions config;
};

struct BenchRun {
  int lookahead = 0;
  stream::RunStats stats;
  stream::EndReason reason = stream::EndReason::end_of_input;
  int64_t restarts = 0;  // of a looped input

  bool live(double fps) const {
    return reason == stream::EndReason::end_of_input && stats.dropped() == 0 &&
           stats.steady_fps() >= kLiveFraction * fps;
  }
  // Why not live, or "" when it is.
  std::string verdict(double fps) const {
    std::vector<std::string> why;
    if (reason != stream::EndReason::end_of_input) why.push_back(std::string("ended: ") + end_reason_name(reason));
    if (stats.dropped() > 0) why.push_back(fmt::format("{} dropped", stats.dropped()));
    if (stats.steady_fps() < kLiveFraction * fps)
      why.push_back(fmt::format("output {:.1f} fps < {:.1f}", stats.steady_fps(), kLiveFraction * fps));
    std::string s;
    for (const auto& w : why) s += (s.empty() ? "" : "; ") + w;
    return s.empty() ? "live: yes" : "live: no (" + s + ")";
  }
};

Config with_lookahead(const Config& config, int lookahead) {
  Config c = config;
  c.set("retarget.lookahead=" + std::to_string(lookahead));
  return c;
}

// The Retarget stage's own check (the lookahead must be shorter than its window at this rate),
// made for every lookahead before the first run starts.
void check_lookahead(const Config& config, const StageModels& models, const VideoInfo& info) {
  solver::RetargetStage stage(*models.body, solver::retarget_stage_options(config, *models.body));
  VideoInfo opened = info;
  opened.camera = pipeline_options(config, info).camera;  // the runs' camera
  stage.open(opened);
}

// Prints the counts so far each second until the run ends.
void show_progress(std::stop_token stop, const stream::Pipeline& pipeline, int lookahead) {
  const auto start = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::condition_variable_any tick;
  std::unique_lock lock(mutex);
  while (!tick.wait_for(lock, stop, std::chrono::seconds(1), [&] { return stop.stop_requested(); })) {
    const stream::Progress p = pipeline.progress();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "bench-latency [lookahead %d, %5.1f s] %lld offered, %lld kept, %lld dropped\n", lookahead,
                 s, static_cast<long long>(p.offered), static_cast<long long>(p.written),
                 static_cast<long long>(p.dropped));
  }
}

nlohmann::json run_json(const BenchRun& run, double fps) {
  const stream::RunStats& s = run.stats;
  const stream::Percentiles l = s.latency();
  nlohmann::json stages = nlohmann::json::array();
  for (size_t i = 0; i < s.stage_names().size(); ++i) {
    const stream::Percentiles p = s.stage(i);
    stages.push_back({{"name", s.stage_names()[i]},
                      {"p50_ms", p.p50},
                      {"p95_ms", p.p95},
                      {"mean_ms", p.mean},
                      {"cpu_ms_per_frame", s.stage_cpu_ms_per_frame(i)}});
  }
  return {{"lookahead", run.lookahead},
          {"offered", s.frames_in()},
          {"kept", s.frames_out()},
          {"dropped", s.dropped()},
          {"drops", s.drops()},
          {"kept_fraction", s.frames_in() > 0 ? static_cast<double>(s.frames_out()) / s.frames_in() : 0.0},
          {"output_fps", s.steady_fps()},
          {"latency_ms", {{"p50", l.p50}, {"p95", l.p95}, {"p99", l.p99}, {"max", l.max}, {"mean", l.mean}}},
          {"cpu_ms_per_frame", s.cpu_ms_per_frame()},
          {"peak_rss_mb", s.peak_rss_mb()},
          {"stages", stages},
          {"live", run.live(fps)},
          {"verdict", run.verdict(fps)},
          {"end_reason", end_reason_name(run.reason)},
          {"input_restarts", run.restarts},
          {"stats", s.to_json()}};
}

struct Row {
  std::string lookahead, offered, kept, dropped, kept_percent, fps, p50, p95, p99, max, mean, cpu, rss, live;
};

Row row(const BenchRun& run, double fps) {
  const stream::RunStats& s = run.stats;
  const stream::Percentiles l = s.latency();
  std::string drops;
  for (const auto& [reason, n] : s.drops()) drops += fmt::format("{}{} {}", drops.empty() ? "" : ", ", n, reason);
  return {std::to_string(run.lookahead),
          std::to_string(s.frames_in()),
          std::to_string(s.frames_out()),
          drops.empty() ? "0" : fmt::format("{} ({})", s.dropped(), drops),
          fmt::format("{:.1f}", s.frames_in() > 0 ? 100.0 * s.frames_out() / s.frames_in() : 0.0),
          fmt::format("{:.2f}", s.steady_fps()),
          fmt::format("{:.1f}", l.p50),
          fmt::format("{:.1f}", l.p95),
          fmt::format("{:.1f}", l.p99),
          fmt::format("{:.1f}", l.max),
          fmt::format("{:.1f}", l.mean),
          fmt::format("{:.1f}", s.cpu_ms_per_frame()),
          fmt::format("{:.0f}", s.peak_rss_mb()),
          run.live(fps) ? "yes" : "no"};
}

// The runs, then the stage times, as aligned text (markdown = false) or Markdown tables.
std::string tables(const std::vector<BenchRun>& runs, double fps, bool markdown) {
  const std::vector<std::string> head{"lookahead", "offered", "kept",   "dropped", "kept %", "output fps",
                                      "p50 ms",    "p95 ms",  "p99 ms", "max ms",  "mean ms", "CPU ms/frame",
                                      "peak RSS MB", "live"};
  std::vector<std::vector<std::string>> cells{head};
  for (const BenchRun& run : runs) {
    const Row r = row(run, fps);
    cells.push_back({r.lookahead, r.offered, r.kept, r.dropped, r.kept_percent, r.fps, r.p50, r.p95, r.p99, r.max,
                     r.mean, r.cpu, r.rss, r.live});
  }
  std::vector<std::vector<std::string>> stages{{"stage (ms)"}};
  for (const BenchRun& run : runs)
    for (const char* what : {"p50", "p95", "mean", "cpu/frame"})
      stages[0].push_back(fmt::format("L={} {}", run.lookahead, what));
  if (!runs.empty())
    for (size_t i = 0; i < runs[0].stats.stage_names().size(); ++i) {
      std::vector<std::string> line{runs[0].stats.stage_names()[i]};
      for (const BenchRun& run : runs) {
        const stream::Percentiles p = run.stats.stage(i);
        for (double v : {p.p50, p.p95, p.mean, run.stats.stage_cpu_ms_per_frame(i)})
          line.push_back(fmt::format("{:.2f}", v));
      }
      stages.push_back(line);
    }
  auto format = [&](const std::vector<std::vector<std::string>>& t) {
    std::vector<size_t> width(t[0].size(), 0);
    for (const auto& line : t)
      for (size_t c = 0; c < line.size(); ++c) width[c] = std::max(width[c], line[c].size());
    std::string out;
    for (size_t r = 0; r < t.size(); ++r) {
      for (size_t c = 0; c < t[r].size(); ++c) {
        if (markdown) out += "| ";
        // Names left, figures right.
        out += c == 0 ? fmt::format("{:<{}}", t[r][c], width[c]) : fmt::format("{:>{}}", t[r][c], width[c]);
        if (markdown || c + 1 < t[r].size()) out += markdown ? " " : "  ";
      }
      out += markdown ? "|\n" : "\n";
      if (markdown && r == 0) {
        for (size_t c = 0; c < t[r].size(); ++c) out += "|" + std::string(width[c] + 1, '-') + (c ? ":" : "-");
        out += "|\n";
      }
    }
    return out;
  };
  return format(cells) + "\n" + format(stages);
}

std::string rule_text(double fps) {
  return fmt::format("live = no frame dropped and an output rate of at least {:.0f}% of {:.3g} fps ({:.2f} fps)",
                     100 * kLiveFraction, fps, kLiveFraction * fps);
}

void write_reports(const fs::path& dir, const BenchOptions& o, const VideoInfo& input, double fps, int64_t frames,
                   const std::vector<BenchRun>& runs) {
  nlohmann::json j;
  j["input"] = {{"spec", o.input}, {"description", input.description}, {"width", input.width},
                {"height", input.height}, {"fps", input.fps.value()}, {"live", input.live}};
  j["target"] = o.target;
  j["output"] = o.output;
  j["fps"] = fps;
  j["seconds"] = o.seconds;
  j["frames_per_run"] = frames;
  j["rule"] = rule_text(fps);
  j["runs"] = nlohmann::json::array();
  for (const BenchRun& run : runs) j["runs"].push_back(run_json(run, fps));
  write_report((dir / "latency.json").string(), j);

  const fs::path md = dir / "latency.md";
  std::ofstream out(md);
  out << fmt::format("# Latency: {} at {:.3g} fps, {} frames per run\n\n", o.input, fps, frames)
      << tables(runs, fps, true) << "\n";
  for (const BenchRun& run : runs) out << fmt::format("- lookahead {}: {}\n", run.lookahead, run.verdict(fps));
  out << "\n" << rule_text(fps) << "; output rate = frames written per second between the first write and the "
      << "capture of the last frame written (a run shorter than its latency: frames written / run time).\n";
  if (!out) throw OutputError(md.string() + ": cannot write the report");

  std::vector<LatencySamples> series;
  for (const BenchRun& run : runs) {
    LatencySamples s{fmt::format("lookahead {} ({} frames, p50 {:.0f} ms)", run.lookahead, run.stats.frames_out(),
                                 run.stats.latency().p50),
                     {}};
    s.ms = run.stats.latency_series().distribution();
    series.push_back(std::move(s));
  }
  const fs::path png = dir / "latency_histogram.png";
  const std::string title = fmt::format("{} at {:.3g} fps: end-to-end latency", fs::path(o.input).filename().string(), fps);
  if (!cv::imwrite(png.string(), latency_histogram(series, title)))
    throw OutputError(png.string() + ": cannot write the histogram");
}

void bench(const BenchOptions& o) {
  Config config = o.config.load();
  StageShortcuts shortcuts;
  shortcuts.target = o.target;
  shortcuts.apply(config);
  if (o.sample_every > 0 && o.report.empty()) throw UsageError("--sample-every: needs --report, the folder the samples go in");
  if (!o.report.empty()) {
    std::error_code error;
    fs::create_directories(o.report, error);
    if (error || !fs::is_directory(o.report))
      throw OutputError(o.report + ": cannot create the report folder" + (error ? ": " + error.message() : ""));
  }
  InterruptibleRun interruptible(config);
  const io::LoopingSource::Opener open = [&] { return io::open_source(o.input, config, interruptible.cancel()); };
  const VideoInfo input = open()->info();
  if (input.live && o.fps > 0) throw UsageError("--fps: " + input.description + " is a camera: it sets its own rate");
  const Rational rate = o.fps > 0 ? io::rational_fps(o.fps) : input.fps;
  if (!rate.valid()) throw UsageError(input.description + ": the input has no frame rate: give --fps");
  const double fps = rate.value();
  io::make_sink(o.output, config);  // a bad output is a usage error before the models load
  const StageModels models(config);

  std::vector<int> lookaheads = o.lookaheads;
  if (lookaheads.empty()) lookaheads.push_back(static_cast<int>(config.get_int("retarget.lookahead", 0, 10000)));
  VideoInfo paced = input;
  paced.fps = rate;
  for (int lookahead : lookaheads) check_lookahead(with_lookahead(config, lookahead), models, paced);

  const int64_t frames = std::max<int64_t>(1, std::llround(o.seconds * fps));
  std::vector<BenchRun> runs;
  stream::RunResult result;
  for (int lookahead : lookaheads) {
    const Config c = with_lookahead(config, lookahead);
    const io::LoopingSource* looping = nullptr;
    std::unique_ptr<io::Source> source;
    if (input.live) {
      source = open();
    } else {
      auto l = std::make_unique<io::LoopingSource>(open, rate);
      looping = l.get();
      source = std::move(l);
    }
    stream::PipelineOptions options = pipeline_options(c, source->info());
    options.drop_when_full = true;
    options.pace = !input.live;  // a camera paces itself
    options.max_frames = frames;
    if (!o.trace.empty())
      options.trace_path = lookaheads.size() > 1 ? fmt::format("{}.L{}.json", o.trace, lookahead) : o.trace;
    std::optional<RunSampler> sampler;
    if (o.sample_every > 0) {
      sampler.emplace(fs::path(o.report) / fmt::format("timeline_L{}", lookahead),
                      fmt::format("{} at {:.3g} fps, lookahead {}", fs::path(o.input).filename().string(), fps,
                                  lookahead),
                      o.sample_every);
      options.on_written = [&sampler](const FramePacket& p, int64_t ns) { sampler->written(p, ns); };
    }
    auto stages = run_stages(c, models, {}, source->info());
    stream::Pipeline pipeline(std::move(source), std::move(stages), io::make_sink(o.output, c), options);
    {
      std::jthread progress, sampling;
      if (!o.quiet) progress = std::jthread(show_progress, std::cref(pipeline), lookahead);
      if (sampler) sampling = std::jthread([&](std::stop_token stop) { sampler->run(stop, pipeline); });
      result = interruptible.run(pipeline);
    }
    if (sampler) sampler->rethrow();
    runs.push_back({lookahead, pipeline.stats(), result.reason, looping ? looping->restarts() : 0});
    if (result.reason != stream::EndReason::end_of_input) break;
  }

  std::fprintf(stderr, "bench-latency: %s at %.3g fps, %lld frames (%.3g s) per run\n%s\n",
               input.description.c_str(), fps, static_cast<long long>(frames), o.seconds,
               tables(runs, fps, false).c_str());
  for (const BenchRun& run : runs) std::fprintf(stderr, "lookahead %d: %s\n", run.lookahead, run.verdict(fps).c_str());
  if (!o.report.empty()) write_reports(o.report, o, input, fps, frames, runs);
  interruptible.finish(result, runs.back().stats);
}

}  // namespace

void add_bench_latency_command(CLI::App& root) {
  // CLI::PositiveNumber's message spells out the whole double range; this one says what is wrong.
  const CLI::Validator positive(
      [](std::string& value) {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        return end != value.c_str() && *end == '\0' && v > 0 ? std::string() : "must be a number above 0, not " + value;
      },
      "> 0");
  auto opts = std::make_shared<BenchOptions>();
  auto* cmd = root.add_subcommand("bench-latency",
                                  "Play an input as a live camera through the whole pipeline and report whether it "
                                  "keeps up: drops, latency and stage times per lookahead");
  cmd->add_option("-i,--input", opts->input,
                  "Source, played as a camera: paced at --fps, and started again from its first frame when it "
                  "ends (a camera does not end; timestamps keep rising). A V4L2 camera is used as it is")
      ->required();
  cmd->add_option("--target", opts->target, "The target actor (NAME.doppel, from `doppel build-target`)")->required();
  cmd->add_option("--fps", opts->fps,
                  "Offer frame i at start + i/FPS, as a camera at this rate would (default: the input's own rate); "
                  "the stages see this rate too")
      ->check(positive);
  cmd->add_option("--seconds", opts->seconds, "Offer this many seconds of frames per run (default 60)")
      ->check(positive);
  cmd->add_option("--lookahead", opts->lookaheads,
                  "Retarget lookahead(s) in frames, one run each, e.g. --lookahead 0 15 (default: retarget.lookahead); "
                  "each must be shorter than the retarget window, checked before the first run")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("-o,--output", opts->output, "Where the frames go (default null: discarded); see Outputs below");
  cmd->add_option("--sample-every", opts->sample_every,
                  "With --report: every this many seconds of each run, a row of DIR/timeline_L<lookahead>.csv "
                  "(frames offered, written and dropped so far, resident MB, the process's CPU, the latency of "
                  "the interval's frames), each frame's latency in DIR/timeline_L<lookahead>_frames.csv, and "
                  "the chart DIR/timeline_L<lookahead>.png at the end: what a soak reads")
      ->check(positive);
  cmd->add_option("--trace", opts->trace,
                  "Write a Chrome trace-event JSON (open in Perfetto) with one slice per frame per stage; with "
                  "several lookaheads, FILE.L<lookahead>.json for each");
  cmd->add_option("--report", opts->report,
                  "Write DIR/latency.json (the figures and each run's full stats), DIR/latency.md (the tables) and "
                  "DIR/latency_histogram.png (end-to-end latency per lookahead); DIR is created");
  opts->config.add_to(*cmd);
  cmd->add_flag("-q,--quiet", opts->quiet, "No progress lines during the runs (the result table is still printed)");
  cmd->footer(
      "Each run is `doppel run --target` (Detect, Fit, Retarget, Render, as configured) fed like a\n"
      "live camera: a frame that finds the first queue full (stream.queue_capacity) is dropped and\n"
      "counted, never waited for. Each run offers round(seconds × fps) frames.\n\n"
      "Reading the result (a table on stderr, per lookahead):\n"
      "  offered, kept, dropped  frames read from the input, written to the output, lost (by reason)\n"
      "  output fps              frames written per second between the first write and the capture\n"
      "                          of the last frame written (start-up and end-of-input flush excluded;\n"
      "                          a run shorter than its latency: frames written / run time)\n"
      "  p50 … mean ms           end-to-end latency, capture → written; it includes the lookahead\n"
      "                          (L frames = L / fps seconds) and the Fit stage's smoothing lookahead\n"
      "  stage (ms)              time inside each stage per frame (p50, p95, mean)\n"
      "  live: yes               no frame was dropped and the output fps is at least 0.98 × fps;\n"
      "                          otherwise live: no, saying why\n\n" +
      io::source_spec_help() + "\n" + io::sink_spec_help() + "\n" + exit_codes_help());
  cmd->callback([opts] { bench(*opts); });
}

}  // namespace doppel::apps
