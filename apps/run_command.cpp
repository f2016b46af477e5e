// `doppel run`: the live pipeline from an input to an output, with latency reports.
// source ─► Detect ─► (pose overlay) ─► Fit ─► Retarget ─► (motion writers) ─► (body overlay)
// ─► Render ─► sink; the stages in brackets are debug outputs, and each stage is optional ([run]).

#include <cstdio>
#include <fstream>
#include <optional>
#include <vector>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/exit_codes.h"
#include "apps/interruptible_run.h"
#include "apps/retarget_figures.h"
#include "apps/run_setup.h"
#include "core/error.h"
#include "io/open.h"
#include "io/simple_sinks.h"
#include "stream/pipeline.h"

namespace doppel::apps {

namespace {

struct RunOptions {
  std::string input, output;
  std::string stats_json, trace;
  std::vector<std::string> motion_out;
  std::string poses_out;
  StageShortcuts shortcuts;
  int64_t frames = -1;
  bool print_ffmpeg = false;
  bool quiet = false;
  ConfigOptions config;
};

void write_stats(const std::string& path, const RunOptions& o, const VideoInfo& info,
                 const stream::RunStats& stats, const stream::RunResult& result,
                 const std::optional<eval::RetargetReport>& retargeted) {
  nlohmann::json j = stats.to_json();
  if (retargeted) j["retarget"] = retargeted->to_json();
  j["input"] = {{"spec", o.input}, {"description", info.description}, {"width", info.width},
                {"height", info.height}, {"fps", info.fps.value()}, {"pixel_format", info.pixel_format},
                {"live", info.live}};
  j["output"] = o.output;
  j["end_reason"] = end_reason_name(result.reason);
  if (result.error) j["error"] = result.error->what();
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw OutputError(path + ": cannot write stats");
}

void run(const RunOptions& o) {
  Config config = o.config.load();
  o.shortcuts.apply(config);
  InterruptibleRun interruptible(config);

  auto source = io::open_source(o.input, config, interruptible.cancel());
  const VideoInfo info = source->info();
  stream::PipelineOptions options = pipeline_options(config, info);
  options.trace_path = o.trace;
  options.max_frames = o.frames;
  auto sink = io::make_sink(o.output, config);
  // A signal while the body model, the target or the detector's models load ends the command
  // once that one is loaded (loading cannot be cut short); one during the flush lets the pipeline
  // finish or abandon the frames in flight.
  interruptible.hold("models");
  const StageModels models(config, [&] {
    interruptible.stop_if_interrupted();
    interruptible.hold("target");
  });
  interruptible.stop_if_interrupted();
  auto stages = run_stages(config, models, {o.motion_out, o.poses_out}, info);
  std::optional<RetargetFigures> figures;
  if (config.get_bool("run.retarget")) {
    figures.emplace(*models.body, *options.camera, config.get_int("retarget.lookahead", 0, 100000));
    options.on_written = [&figures](const FramePacket& p, int64_t) { figures->written(p); };
  }
  interruptible.stop_if_interrupted();
  options.on_input_end = [&interruptible] { interruptible.hold("flush"); };
  if (o.print_ffmpeg) {
    auto kind = io::sink_kind(o.output);
    if (kind == io::SinkKind::raw) {
      std::fprintf(stderr, "%s\n", io::ffmpeg_command_for_raw(info).c_str());
    } else if (kind == io::SinkKind::y4m) {
      std::fprintf(stderr, "ffmpeg -f yuv4mpegpipe -i - out.mp4\n");
    } else {
      spdlog::warn("--print-ffmpeg applies to pipe outputs (-, raw:-); the output here is {}", o.output);
    }
  }

  stream::Pipeline pipeline(std::move(source), std::move(stages), std::move(sink), options);
  stream::RunResult result = interruptible.run(pipeline);

  const auto& stats = pipeline.stats();
  const std::optional<eval::RetargetReport> retargeted = figures ? figures->report() : std::nullopt;
  if (!o.quiet) {
    std::fprintf(stderr, "%s", stats.summary().c_str());
    if (retargeted) std::fprintf(stderr, "constraints (target vs where it must be):\n%s", retargeted->constraint_summary().c_str());
  }
  if (!o.stats_json.empty()) write_stats(o.stats_json, o, info, stats, result, retargeted);

  interruptible.finish(result, stats);
}

}  // namespace

void add_run_command(CLI::App& root) {
  auto opts = std::make_shared<RunOptions>();
  auto* cmd = root.add_subcommand("run", "Run the pipeline from an input to an output");
  cmd->add_option("-i,--input", opts->input, "Source: file, y4m pipe, image sequence or camera")->required();
  cmd->add_option("-o,--output", opts->output, "Sink: pipe, file, PNG sequence, V4L2 device or null")->required();
  opts->config.add_to(*cmd);
  cmd->add_option("--frames", opts->frames, "Stop after the first N frames of the input")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--stats-json", opts->stats_json, "Write frame counts, drops, latency and per-stage times as JSON");
  cmd->add_option("--trace", opts->trace, "Write a Chrome trace-event JSON (open in Perfetto) with one slice per frame per stage");
  cmd->add_option("--motion-out", opts->motion_out,
                  "Write the motion: FILE.jsonl (a JSON object per frame) or FILE.bvh (the driving skeleton); "
                  "the fitted source's, or the target's when retargeting; repeatable; needs run.fit = true");
  cmd->add_option("--poses-out", opts->poses_out,
                  "Write Detect's landmarks, a JSON object per frame (as `doppel detect --jsonl` writes them); "
                  "needs run.detect = true");
  cmd->add_option("--target-shape", opts->shortcuts.target_shape,
                  "Retarget onto this shape (name=value,... or a TOML file, see `doppel body --help`) and draw "
                  "it: sets run.fit, run.retarget, retarget.target_shape and, unless set, run.overlay = target");
  cmd->add_option("--target", opts->shortcuts.target,
                  "The target actor (NAME.doppel, from `doppel build-target`): retarget onto it and draw it in place "
                  "of the source actor; sets run.fit, run.retarget, run.render and render.target");
  cmd->add_option("--background", opts->shortcuts.background,
                  "What the target is drawn over: inpainted (the scene without the source actor; default), source "
                  "(the frame as it is), or an image or video file; sets render.background");
  cmd->add_option("--layout", opts->shortcuts.layout,
                  "output (the result alone; default) or side-by-side (source | result); sets render.layout");
  cmd->add_option("--constraints", opts->shortcuts.constraints,
                  "Retargeting constraints file (JSON, see `doppel retarget --help`): sets retarget.constraints");
  cmd->add_flag("--print-ffmpeg", opts->print_ffmpeg, "Print on stderr the ffmpeg command that reads this pipe output");
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print the summary on stderr");
  cmd->footer(io::source_spec_help() + "\n" + io::sink_spec_help() +
              "\nStages: Detect (BlazePose landmarks and person mask; run.detect, [detect]), then with\n"
              "--set run.overlay=pose the skeleton and mask drawn on the frames; Fit (the source\n"
              "actor's body in the camera frame; --set run.fit=true, [camera], [fit]), then with\n"
              "--set run.overlay=fit the fitted body drawn on the frames ([view]); Retarget (the motion\n"
              "carried onto the target's body; --target-shape or --set run.retarget=true, [retarget]),\n"
              "then with run.overlay=target the target's body drawn on the frames. Retarget holds\n"
              "retarget.lookahead frames back: that many frames of latency. Render (--target: the target\n"
              "actor ray cast in the retargeted pose, textured from its reference views, over the scene\n"
              "with the source actor removed; [render], [background]).\n"
              "File and pipe inputs never drop a frame: the output has exactly as many frames as\n"
              "the input. Live inputs (V4L2, or --set input.pace=true) drop at the source when the\n"
              "pipeline falls behind; drops are counted per reason in the summary.\n"
              "SIGINT/SIGTERM: stream.on_interrupt=finish lets frames in flight reach the output,\n"
              "=abandon drops them; a second signal always abandons. The output is flushed and the\n"
              "reports written either way.\n\n" +
              exit_codes_help());
  cmd->callback([opts] { run(*opts); });
}

}  // namespace doppel::apps
