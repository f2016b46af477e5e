// `doppel run`: the live pipeline from an input to an output, with latency reports.
// source ─► Detect ─► (pose overlay) ─► Fit ─► Retarget ─► (motion writers) ─► (body overlay)
// ─► Render ─► sink; the stages in brackets are debug outputs, and each stage is optional ([run]).

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/exit_codes.h"
#include "apps/interruptible_run.h"
#include "apps/body_overlay_stage.h"
#include "apps/motion_writers.h"
#include "apps/pose_overlay.h"
#include "apps/render_options.h"
#include "apps/user_constraints_file.h"
#include "body/body_model.h"
#include "core/error.h"
#include "detect/detect_stage.h"
#include "solver/fit_stage.h"
#include "solver/retarget_stage.h"
#include "io/open.h"
#include "io/simple_sinks.h"
#include "stream/pipeline.h"

namespace doppel::apps {

namespace {

struct RunOptions {
  std::string input, output;
  std::string stats_json, trace;
  std::vector<std::string> motion_out;
  std::string target_shape, constraints, target, background, layout;
  int64_t frames = -1;
  bool print_ffmpeg = false;
  bool quiet = false;
  ConfigOptions config;
};

const char* reason_text(stream::EndReason r) {
  switch (r) {
    case stream::EndReason::end_of_input: return "end_of_input";
    case stream::EndReason::error: return "error";
    case stream::EndReason::interrupted: return "interrupted";
    case stream::EndReason::broken_pipe: return "broken_pipe";
  }
  return "unknown";
}

void write_stats(const std::string& path, const RunOptions& o, const VideoInfo& info,
                 const stream::RunStats& stats, const stream::RunResult& result) {
  nlohmann::json j = stats.to_json();
  j["input"] = {{"spec", o.input}, {"description", info.description}, {"width", info.width},
                {"height", info.height}, {"fps", info.fps.value()}, {"pixel_format", info.pixel_format},
                {"live", info.live}};
  j["output"] = o.output;
  j["end_reason"] = reason_text(result.reason);
  if (result.error) j["error"] = result.error->what();
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw OutputError(path + ": cannot write stats");
}

render::OverlayStyle overlay_style(const Config& config) {
  render::OverlayStyle style;
  const std::string mode = config.get_choice("view.fit", {"shaded", "wireframe", "skeleton"});
  style.mode = mode == "shaded"      ? render::OverlayMode::shaded
               : mode == "wireframe" ? render::OverlayMode::wireframe
                                     : render::OverlayMode::skeleton;
  style.opacity = config.get_double("view.opacity", 0, 1);
  return style;
}

// The stages between source and sink, in order, as the [run] section configures them. `model`
// is the body model, loaded when a stage needs it; `target` the target actor (run.render);
// `motion_out` the --motion-out files; `info` the input's format.
std::vector<std::unique_ptr<Stage>> run_stages(const Config& config, const body::BodyModel* model,
                                               const TargetModel* target,
                                               const std::vector<std::string>& motion_out, const VideoInfo& info) {
  const double fps = info.fps.value();
  const bool detect = config.get_bool("run.detect");
  const bool fit = config.get_bool("run.fit");
  const bool retarget = config.get_bool("run.retarget");
  const bool render = config.get_bool("run.render");
  if (render && !retarget) throw UsageError("run.render = true draws the retargeted target: it needs run.retarget = true");
  const std::string overlay = config.get_choice("run.overlay", {"none", "pose", "fit", "target"});
  if (overlay == "pose" && !detect)
    throw UsageError("run.overlay = \"pose\" draws what Detect finds: it needs run.detect = true");
  if (fit && !detect) throw UsageError("run.fit = true fits what Detect finds: it needs run.detect = true");
  if (retarget && !fit) throw UsageError("run.retarget = true retargets the fitted motion: it needs run.fit = true");
  if (overlay == "fit" && !fit) throw UsageError("run.overlay = \"fit\" draws the fitted body: it needs run.fit = true");
  if (overlay == "target" && !retarget)
    throw UsageError("run.overlay = \"target\" draws the retargeted body: it needs run.retarget = true");
  if (!motion_out.empty() && !fit) throw UsageError("--motion-out writes the fitted motion: it needs run.fit = true");
  std::vector<std::unique_ptr<Stage>> stages;
  if (detect)
    stages.push_back(std::make_unique<detect::DetectStage>(detect::detect_stage_options(config)));
  if (overlay == "pose") stages.push_back(std::make_unique<PoseOverlay>());
  if (!fit) return stages;
  const solver::FitStageOptions options = solver::fit_stage_options(config, *model);
  stages.push_back(std::make_unique<solver::FitStage>(*model, options));
  if (retarget) {
    solver::RetargetStageOptions r = solver::retarget_stage_options(config, *model);
    if (render) r.target_shape = target->shape;
    if (const std::string file = config.get_string("retarget.constraints"); !file.empty())
      r.constraints = load_user_constraints(file, fps, -1, solver::camera_from_motion().transpose());
    stages.push_back(std::make_unique<solver::RetargetStage>(*model, r));
  }
  const MotionOf what = retarget ? MotionOf::target : MotionOf::source;
  for (const std::string& path : motion_out) stages.push_back(std::make_unique<MotionWriter>(*model, path, what));
  if (overlay == "fit" || overlay == "target")
    stages.push_back(std::make_unique<BodyOverlayStage>(*model, options.camera, overlay_style(config),
                                                        overlay == "fit" ? MotionOf::source : MotionOf::target));
  if (render)
    stages.push_back(std::make_unique<render::RenderStage>(
        *model, *target, render_stage_options(config, options.camera.make(info.width, info.height))));
  return stages;
}

void run(const RunOptions& o) {
  Config config = o.config.load();
  if (!o.target_shape.empty()) {
    config.set("run.fit=true");
    config.set("run.retarget=true");
    if (config.get_string("run.overlay") == "none") config.set("run.overlay=target");
    config.set("retarget.target_shape=" + o.target_shape);
  }
  if (!o.constraints.empty()) config.set("retarget.constraints=" + o.constraints);
  if (!o.target.empty()) {
    config.set("run.fit=true");
    config.set("run.retarget=true");
    config.set("run.render=true");
    config.set("render.target=" + o.target);
  }
  if (!o.background.empty()) config.set("render.background=" + o.background);
  if (!o.layout.empty()) config.set("render.layout=" + o.layout);
  const size_t capacity = static_cast<size_t>(config.get_int("stream.queue_capacity", 1, 1024));
  const std::string live = config.get_choice("input.live", {"auto", "true", "false"});
  const bool pace = config.get_bool("input.pace");
  InterruptibleRun interruptible(config);

  auto source = io::open_source(o.input, config, interruptible.cancel());
  const VideoInfo info = source->info();
  auto sink = io::make_sink(o.output, config);
  // After the input and output are known good: loading the models takes a while.
  std::optional<body::BodyModel> model;
  if (config.get_bool("run.fit")) model = body::BodyModel::load(body::BodyModel::default_dir());
  std::optional<TargetModel> target;
  if (config.get_bool("run.render")) target = load_target(config, *model);
  auto stages = run_stages(config, model ? &*model : nullptr, target ? &*target : nullptr, o.motion_out, info);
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

  stream::PipelineOptions options;
  options.queue_capacity = capacity;
  options.drop_when_full = live == "auto" ? info.live : live == "true";
  options.pace = pace;
  options.trace_path = o.trace;
  options.max_frames = o.frames;
  stream::Pipeline pipeline(std::move(source), std::move(stages), std::move(sink), options);
  stream::RunResult result = interruptible.run(pipeline);

  const auto& stats = pipeline.stats();
  if (!o.quiet) std::fprintf(stderr, "%s", stats.summary().c_str());
  if (!o.stats_json.empty()) write_stats(o.stats_json, o, info, stats, result);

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
  cmd->add_option("--target-shape", opts->target_shape,
                  "Retarget onto this shape (name=value,... or a TOML file, see `doppel body --help`) and draw "
                  "it: sets run.fit, run.retarget, retarget.target_shape and, unless set, run.overlay = target");
  cmd->add_option("--target", opts->target,
                  "The target actor (NAME.doppel, from `doppel build-target`): retarget onto it and draw it in place "
                  "of the source actor; sets run.fit, run.retarget, run.render and render.target");
  cmd->add_option("--background", opts->background,
                  "What the target is drawn over: inpainted (the scene without the source actor; default), source "
                  "(the frame as it is), or an image or video file; sets render.background");
  cmd->add_option("--layout", opts->layout,
                  "output (the result alone; default) or side-by-side (source | result); sets render.layout");
  cmd->add_option("--constraints", opts->constraints,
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
