#include "apps/paired_benchmark.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "apps/retarget_figures.h"
#include "apps/run_setup.h"
#include "apps/target_builder.h"
#include "core/error.h"
#include "eval/acceptance_window.h"
#include "io/open.h"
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
  RetargetFigures figures(config.get_int("retarget.lookahead", 0, 100000));
  RunHooks hooks;
  figures.observe(hooks);
  auto stages = run_stages(config, models, {}, info, hooks);
  stream::PipelineOptions options = pipeline_options(config, info);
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

eval::PaperTables run_paper_benchmark(const body::BodyModel& model, const Config& config,
                                      const PaperBenchOptions& options,
                                      const std::function<void(const std::string&)>& progress) {
  std::vector<const PaperVariant*> variants;
  for (const PaperVariant& v : paper_variants())
    if (options.variants.empty() || std::find(options.variants.begin(), options.variants.end(), v.name) != options.variants.end())
      variants.push_back(&v);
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
  fs::create_directories(options.report / "targets");
  fs::create_directories(options.report / "videos");

  // One target per actor that is retargeted onto, from its turn-around clip.
  std::map<std::string, TargetModel> targets;
  for (const Clip* pair : pairs) {
    if (targets.count(pair->actor)) continue;
    const Clip& turn = find_clip(clips, "turnaround_" + pair->actor, pair->name);
    Config c = config;
    c.set(fmt::format("camera.focal={}", turn.focal));
    progress(fmt::format("target {}: building from {}", pair->actor, (turn.dir / "video.mkv").string()));
    TargetBuildOptions build{{(turn.dir / "video.mkv").string()}, pair->actor, options.views, options.texture_size, true};
    if (options.given_statures) build.stature = benchmark.statures.at(pair->actor);
    TargetModel target = build_target_model(model, c, build, [&](const std::string& line) { progress("  " + line); });
    write_target_model(options.report / "targets" / (pair->actor + ".doppel"), model, target);
    progress(fmt::format("target {}: stature {:.3f} m (truth {:.3f} m)", pair->actor, target.stature,
                         benchmark.statures.at(pair->actor)));
    targets.emplace(pair->actor, std::move(target));
  }

  eval::PaperTables tables;
  tables.data = options.data.string();
  tables.statures = options.given_statures ? "given" : "estimated";
  for (const auto& [actor, target] : targets)
    tables.targets.push_back({actor, benchmark.statures.at(actor), target.stature});
  for (const PaperVariant* v : variants) tables.variants.push_back(v->name);
  int done = 0;
  const int total = static_cast<int>(pairs.size() * variants.size());
  for (const Clip* pair : pairs) {
    const Clip& source = find_clip(clips, pair->motion + "_" + pair->source_actor, pair->name);
    for (const PaperVariant* v : variants) {
      const auto start = std::chrono::steady_clock::now();
      progress(fmt::format("run {}/{}: {} onto {} ({}), {}", ++done, total, source.name, pair->actor, pair->motion, v->name));
      Config c = config;
      for (const std::string& o : v->overrides) c.set(o);
      if (options.given_statures) c.set(fmt::format("fit.stature={}", benchmark.statures.at(pair->source_actor)));
      const fs::path out = options.report / "videos" / (pair->name + "__" + v->name + ".mkv");
      const RunOutcome outcome = run_pipeline(model, targets.at(pair->actor), c, source, out);
      eval::PairRun run;
      run.motion = pair->motion;
      run.source_actor = pair->source_actor;
      run.target_actor = pair->actor;
      run.variant = v->name;
      run.frames_in = outcome.frames_in;
      run.frames_out = outcome.frames_out;
      run.retarget = outcome.retarget;
      const eval::VideoScoreReport whole = score(out, *pair, outcome.frames_out, false);
      run.ssim = whole.ssim(), run.mse = whole.mse(), run.psnr = whole.psnr();
      const eval::VideoScoreReport person = score(out, *pair, outcome.frames_out, true);
      run.person_ssim = person.ssim(), run.person_mse = person.mse();
      run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress(fmt::format("  {} frames, constraints {:.2f} px direct → {:.2f} px retargeted, SSIM {:.3f}, MSE {:.1f}",
                           run.frames_out, run.direct_px(), run.retarget_px(), run.ssim ? run.ssim->mean : 0.0,
                           run.mse ? run.mse->mean : 0.0));
      tables.runs.push_back(std::move(run));
    }
  }
  return tables;
}

}  // namespace doppel::apps
