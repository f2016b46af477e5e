#include "apps/paired_benchmark.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "apps/retarget_figures.h"
#include "apps/run_setup.h"
#include "apps/report_file.h"
#include "apps/target_builder.h"
#include "batch/job.h"
#include "body/kinematics.h"
#include "core/error.h"
#include "eval/acceptance_window.h"
#include "io/open.h"
#include "io/target_file.h"
#include "stream/pipeline.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot be read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

struct Clip {
  std::string name, kind, actor, motion, source_actor;
  fs::path dir;
  int64_t frames = 0;
  double focal = 0;  // the camera's, pixels
};

struct Benchmark {
  std::map<std::string, Clip> clips;       // by name
  std::map<std::string, double> statures;  // per actor, metres
};

// The benchmark's clips, each checked for the files the protocol reads, and its actors' statures.
Benchmark read_benchmark(const fs::path& data) {
  const fs::path manifest_path = data / "manifest.json";
  const json manifest = read_json(manifest_path);
  if (manifest.value("format", "") != "doppel-synth")
    throw InputError(manifest_path.string() + ": not a benchmark written by `doppel synth` (format is not \"doppel-synth\")");
  Benchmark benchmark;
  std::map<std::string, Clip>& clips = benchmark.clips;
  try {
    for (const json& a : manifest.at("actors"))
      benchmark.statures[a.at("name").get<std::string>()] = a.at("stature").get<double>();
  } catch (const json::exception& e) {
    throw InputError(manifest_path.string() + ": actors: " + e.what());
  }
  try {
    for (const json& c : manifest.at("clips")) {
      Clip clip;
      clip.name = c.at("name").get<std::string>();
      clip.kind = c.at("kind").get<std::string>();
      clip.actor = c.at("actor").get<std::string>();
      if (!c.at("motion").is_null()) clip.motion = c.at("motion").get<std::string>();
      if (c.contains("source_actor") && !c.at("source_actor").is_null())
        clip.source_actor = c.at("source_actor").get<std::string>();
      clip.dir = data / c.at("dir").get<std::string>();
      clip.frames = c.at("frames").get<int64_t>();
      clips[clip.name] = clip;
    }
  } catch (const json::exception& e) {
    throw InputError(manifest_path.string() + ": clips: " + e.what());
  }
  for (auto& [name, clip] : clips) {
    for (const char* file : {"video.mkv", "mask.mkv", "camera.json"})
      if (!fs::exists(clip.dir / file)) throw InputError((clip.dir / file).string() + ": missing (clip " + name + ")");
    const fs::path camera = clip.dir / "camera.json";
    try {
      clip.focal = read_json(camera).at("fx").get<double>();
    } catch (const json::exception& e) {
      throw InputError(camera.string() + ": " + e.what());
    }
    if (!benchmark.statures.count(clip.actor))
      throw InputError(fmt::format("{}: clip {} is of actor {}, who is not among the actors", manifest_path.string(), name,
                                   clip.actor));
  }
  return benchmark;
}

const Clip& find_clip(const std::map<std::string, Clip>& clips, const std::string& name, const std::string& wanted_by) {
  auto it = clips.find(name);
  if (it == clips.end()) throw InputError("the benchmark has no clip " + name + " (wanted by " + wanted_by + ")");
  return it->second;
}

// The whole pipeline on `clip` with `target`: the rendered result is written to `out`, the
// constraint figures gathered from the Retarget stage.
struct RunOutcome {
  int64_t frames_in = 0, frames_out = 0;
  eval::RetargetReport retarget;
};

RunOutcome run_pipeline(const body::BodyModel& model, const TargetModel& target, Config config, const Clip& clip,
                        const fs::path& out) {
  config.set("run.detect=true");
  config.set("run.fit=true");
  config.set("run.retarget=true");
  config.set("run.render=true");
  config.set("run.overlay=none");
  config.set("render.layout=output");
  config.set("output.fourcc=FFV1");  // lossless: the scores are the method's, not the codec's
  config.set(fmt::format("camera.focal={}", clip.focal));
  const fs::path constraints = clip.dir / "constraints.json";
  config.set("retarget.constraints=" + (fs::exists(constraints) ? constraints.string() : std::string()));
  auto source = io::open_source((clip.dir / "video.mkv").string(), config);
  const VideoInfo info = source->info();
  auto sink = io::make_sink(out.string(), config);
  const StageModels models(model, target);
  auto stages = run_stages(config, models, {}, info);
  stream::PipelineOptions options = pipeline_options(config, info);
  RetargetFigures figures(model, *options.camera, config.get_int("retarget.lookahead", 0, 100000));
  options.on_written = [&figures](const FramePacket& p, int64_t) { figures.written(p); };
  options.pace = false;
  options.drop_when_full = false;
  stream::Pipeline pipeline(std::move(source), std::move(stages), std::move(sink), options);
  const stream::RunResult result = pipeline.run();
  if (result.error) throw *result.error;
  RunOutcome outcome;
  outcome.frames_in = pipeline.stats().frames_in();
  outcome.frames_out = pipeline.stats().frames_out();
  if (const auto report = figures.report()) outcome.retarget = *report;
  return outcome;
}

eval::VideoScoreReport score(const fs::path& pred, const Clip& truth, int64_t pred_frames, bool person) {
  const Config config = Config::defaults();
  auto p = io::open_source(pred.string(), config);
  auto r = io::open_source((truth.dir / "video.mkv").string(), config);
  std::unique_ptr<io::Source> m;
  if (person) m = io::open_source((truth.dir / "mask.mkv").string(), config);
  eval::VideoScoreOptions options;
  options.window = eval::acceptance_window(pred_frames, truth.frames);
  return eval::score_videos({*p, pred.string(), *r, (truth.dir / "video.mkv").string(), m.get(),
                             person ? (truth.dir / "mask.mkv").string() : std::string()},
                            options);
}

}  // namespace

const std::vector<PaperVariant>& paper_variants() {
  static const std::vector<PaperVariant> variants = {
      {"method", {}, "the method as configured"},
      {"no_regularisation", {"fit.smoothing=false"}, "without motion regularisation (fit.smoothing = false)"},
      {"no_constraints",
       {"retarget.lambda_3d=0", "retarget.lambda_2d=0"},
       "without the 2D/3D constraints (retarget.lambda_3d = lambda_2d = 0: feet and hands unpinned)"},
      {"no_view_selection",
       {"render.view_selection=false"},
       "without visibility-based view selection (render.view_selection = false: the median texture only)"},
  };
  return variants;
}

PaperPlan plan_paper_benchmark(const PaperBenchOptions& options) {
  for (const std::string& name : options.variants)
    if (std::none_of(paper_variants().begin(), paper_variants().end(), [&](const PaperVariant& v) { return v.name == name; }))
      throw UsageError("--variant " + name + ": unknown (method, no_regularisation, no_constraints, no_view_selection)");
  const Benchmark benchmark = read_benchmark(options.data);
  const std::map<std::string, Clip>& clips = benchmark.clips;
  std::vector<const Clip*> pairs;
  for (const auto& [name, clip] : clips)
    if (clip.kind == "pair" && (options.motions.empty() || std::find(options.motions.begin(), options.motions.end(),
                                                                       clip.motion) != options.motions.end()))
      pairs.push_back(&clip);
  if (pairs.empty())
    throw InputError((options.data / "manifest.json").string() + ": no pair clips to score" +
                     (options.motions.empty() ? "" : " of the motions asked for"));
  PaperPlan plan;
  for (const Clip* pair : pairs) {
    if (std::none_of(plan.targets.begin(), plan.targets.end(), [&](const auto& t) { return t.actor == pair->actor; })) {
      const Clip& turn = find_clip(clips, "turnaround_" + pair->actor, pair->name);
      plan.targets.push_back({pair->actor, turn.dir / "video.mkv", turn.focal, benchmark.statures.at(pair->actor)});
    }
    find_clip(clips, pair->motion + "_" + pair->source_actor, pair->name);
    for (const PaperVariant& v : paper_variants())
      if (options.variants.empty() ||
          std::find(options.variants.begin(), options.variants.end(), v.name) != options.variants.end())
        plan.runs.push_back({pair->name + "__" + v.name, pair->name, pair->motion, pair->source_actor, pair->actor, v.name});
  }
  return plan;
}

fs::path paper_target_path(const PaperBenchOptions& options, const std::string& actor) {
  return options.report / "targets" / (actor + ".doppel");
}

fs::path paper_run_path(const PaperBenchOptions& options, const PaperPlan::Run& run) {
  return options.report / "runs" / (run.name + ".json");
}

void build_paper_target(const body::BodyModel& model, const Config& config, const PaperBenchOptions& options,
                        const PaperPlan& plan, size_t t, const fs::path& out,
                        const std::function<void(const std::string&)>& progress) {
  const PaperPlan::Target& target = plan.targets.at(t);
  Config c = config;
  c.set(fmt::format("camera.focal={}", target.focal));
  progress(fmt::format("target {}: building from {}", target.actor, target.turnaround.string()));
  TargetBuildOptions build{{target.turnaround.string()}, target.actor, options.views, options.texture_size, true};
  if (options.given_statures) build.stature = target.stature;
  const TargetModel built = build_target_model(model, c, build, [&](const std::string& line) { progress("  " + line); });
  fs::create_directories(out.parent_path());
  write_target_model(out, model, built);
  progress(fmt::format("target {}: stature {:.3f} m (truth {:.3f} m)", target.actor, built.stature, target.stature));
}

void run_paper_pair(const body::BodyModel& model, const Config& config, const PaperBenchOptions& options,
                    const PaperPlan& plan, size_t r, const fs::path& out,
                    const std::function<void(const std::string&)>& progress) {
  const PaperPlan::Run& spec = plan.runs.at(r);
  const Benchmark benchmark = read_benchmark(options.data);
  const Clip& pair = find_clip(benchmark.clips, spec.pair, spec.name);
  const Clip& source = find_clip(benchmark.clips, spec.motion + "_" + spec.source_actor, spec.name);
  const fs::path target_path = paper_target_path(options, spec.target_actor);
  if (!fs::exists(target_path))
    throw InputError(target_path.string() + ": missing (the target of run " + spec.name + " is built first)");
  const TargetModel target = io::read_target(target_path, static_cast<int>(model.mesh().vertices.size()),
                                             body::kPoseSize, static_cast<int>(model.shapes().defaults().size()));
  const auto start = std::chrono::steady_clock::now();
  progress(fmt::format("run {}: {} onto {} ({}), {}", spec.name, source.name, spec.target_actor, spec.motion, spec.variant));
  Config c = config;
  const auto variant = std::find_if(paper_variants().begin(), paper_variants().end(),
                                    [&](const PaperVariant& v) { return v.name == spec.variant; });
  for (const std::string& o : variant->overrides) c.set(o);
  if (options.given_statures) c.set(fmt::format("fit.stature={}", benchmark.statures.at(spec.source_actor)));
  // The video is written under a hidden name and renamed once scored, so a run killed half way
  // leaves no half video (and no figures: those are written last).
  const fs::path video = options.report / "videos" / (spec.name + ".mkv");
  const fs::path partial_video = batch::partial_path(video);
  fs::create_directories(video.parent_path());
  const RunOutcome outcome = run_pipeline(model, target, c, source, partial_video);
  eval::PairRun run;
  run.motion = spec.motion;
  run.source_actor = spec.source_actor;
  run.target_actor = spec.target_actor;
  run.variant = spec.variant;
  run.frames_in = outcome.frames_in;
  run.frames_out = outcome.frames_out;
  run.retarget = outcome.retarget;
  const eval::VideoScoreReport whole = score(partial_video, pair, outcome.frames_out, false);
  run.ssim = whole.ssim(), run.mse = whole.mse(), run.psnr = whole.psnr();
  const eval::VideoScoreReport person = score(partial_video, pair, outcome.frames_out, true);
  run.person_ssim = person.ssim(), run.person_mse = person.mse();
  fs::rename(partial_video, video);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress(fmt::format("  {} frames, constraints {:.2f} px direct → {:.2f} px retargeted, SSIM {:.3f}, MSE {:.1f}",
                       run.frames_out, run.direct_px(), run.retarget_px(), run.ssim ? run.ssim->mean : 0.0,
                       run.mse ? run.mse->mean : 0.0));
  fs::create_directories(out.parent_path());
  write_report(out.string(), run.to_json());
}

eval::PaperTables merge_paper_tables(const PaperBenchOptions& options, const PaperPlan& plan) {
  eval::PaperTables tables;
  tables.data = options.data.string();
  tables.statures = options.given_statures ? "given" : "estimated";
  for (const PaperPlan::Target& t : plan.targets) {
    const fs::path path = paper_target_path(options, t.actor);
    if (!fs::exists(path)) throw InputError(path.string() + ": missing (target " + t.actor + " was not built)");
    tables.targets.push_back({t.actor, t.stature, io::read_target_manifest(path).stature});
  }
  for (const PaperVariant& v : paper_variants())
    if (std::any_of(plan.runs.begin(), plan.runs.end(), [&](const auto& r) { return r.variant == v.name; }))
      tables.variants.push_back(v.name);
  for (const PaperPlan::Run& r : plan.runs) {
    const fs::path path = paper_run_path(options, r);
    if (!fs::exists(path)) throw InputError(path.string() + ": missing (run " + r.name + " did not complete)");
    try {
      tables.runs.push_back(eval::PairRun::from_json(read_json(path)));
    } catch (const json::exception& e) {
      throw InputError(path.string() + ": not the figures of a run: " + e.what());
    }
  }
  return tables;
}

eval::PaperTables run_paper_benchmark(const body::BodyModel& model, const Config& config,
                                      const PaperBenchOptions& options, bool resume,
                                      const std::function<void(const std::string&)>& progress) {
  const PaperPlan plan = plan_paper_benchmark(options);
  // Through the same files as the Slurm tasks' (written under a hidden name, then renamed), so
  // both give the same tables.
  const auto complete = [&](const fs::path& path, const std::function<void(const fs::path&)>& make) {
    if (resume && fs::exists(path)) return;
    const fs::path partial = batch::partial_path(path);
    fs::remove_all(partial);
    make(partial);
    fs::remove_all(path);
    fs::rename(partial, path);
  };
  for (size_t t = 0; t < plan.targets.size(); ++t)
    complete(paper_target_path(options, plan.targets[t].actor),
             [&](const fs::path& out) { build_paper_target(model, config, options, plan, t, out, progress); });
  for (size_t r = 0; r < plan.runs.size(); ++r) {
    progress(fmt::format("run {}/{}", r + 1, plan.runs.size()));
    complete(paper_run_path(options, plan.runs[r]),
             [&](const fs::path& out) { run_paper_pair(model, config, options, plan, r, out, progress); });
  }
  return merge_paper_tables(options, plan);
}

}  // namespace doppel::apps
