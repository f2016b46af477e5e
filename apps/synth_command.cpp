// `doppel synth`: writes the paired benchmark (eval/synth_benchmark.h) that `doppel bench-paper`
// scores retargeting on.
#include <chrono>
#include <cstdio>
#include <optional>

#include "apps/commands.h"
#include "body/body_model.h"
#include "eval/synth_benchmark.h"
#include "eval/synth_config.h"

namespace doppel::apps {
namespace {

struct SynthOptions {
  std::string out;
  std::string config;
  std::optional<int> seed;
  bool quiet = false;
};

void run(const SynthOptions& o) {
  eval::SynthConfig config = o.config.empty() ? eval::default_synth_config() : eval::load_synth_config_file(o.config);
  if (o.seed) config.seed = static_cast<uint64_t>(*o.seed);
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const std::string& line) {
    if (o.quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "synth [%6.1f s] %s\n", s, line.c_str());
  };
  const nlohmann::json manifest = eval::generate_synth(model, config, o.out, progress);
  progress(std::to_string(manifest["clips"].size()) + " clips written to " + o.out);
}

}  // namespace

void add_synth_command(CLI::App& root) {
  auto opts = std::make_shared<SynthOptions>();
  auto* cmd = root.add_subcommand("synth", "Write a synthetic paired benchmark: actors, scenes, motions and their ground truth");
  cmd->add_option("-o,--out", opts->out, "The benchmark folder to write (created if absent; files in it are replaced)")
      ->required();
  cmd->add_option("--config", opts->config,
                  "A TOML file overriding configs/synth.toml, the built-in defaults (configs/synth_small.toml: the "
                  "tiny benchmark the tests use)");
  cmd->add_option("--seed", opts->seed, "Seed of the appearances and scenes (default: the config's seed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print progress on stderr");
  cmd->footer(
      "Actors of the config's shapes wear procedural clothes (skin, hair, a plain, striped or checked\n"
      "shirt, trousers or a skirt, shoes) drawn from the seed; each has a scene of its own (floor:\n"
      "wood, tiles or checker; a plain, striped or panelled wall; camera distance and height). Each\n"
      "motion's BVH take is retargeted onto every actor and resampled to the clip rate. A motion with\n"
      "an object gets a box (a post whose face the joint's hand or foot touches where it reaches\n"
      "farthest in the source actor's take) or a cone (on the floor just beyond that reach).\n"
      "Same seed and config: the same benchmark (the .mkv containers carry random ids; their frames\n"
      "are identical).\n"
      "\n"
      "Layout of OUT:\n"
      "  manifest.json   {format: \"doppel-synth\", version: 1, seed, fps, width, height, config (resolved),\n"
      "                  joint_names, actors: [{name, shape, beta, stature, appearance}], scenes: [...],\n"
      "                  motions: [{name, bvh, first_frame, frames}], clips: [{name, kind, actor,\n"
      "                  scene_of, motion, source_actor, frames, dir}]}\n"
      "  clips/turnaround_<actor>/           the actor in an A-pose turning once, in its scene\n"
      "  clips/<motion>_<actor>/             source: the actor performing the motion in its scene\n"
      "  clips/<motion>_<target>_in_<source>/ pair: the target performing the same take in the\n"
      "                  source's scene, staged as the source clip (the retargeting ground truth)\n"
      "Each clip folder:\n"
      "  video.mkv       lossless FFV1 BGR frames\n"
      "  mask.mkv        lossless FFV1, gray in all three channels: 255 where the person covers at\n"
      "                  least half the pixel (and is not behind an object), else 0\n"
      "  camera.json     {width, height, fx, fy, cx, cy, floor: {normal, point}, wall: {normal, point},\n"
      "                  objects: [...]}, camera frame (x right, y down, z forward, metres)\n"
      "  truth.jsonl     per frame {frame, time, joints_3d (camera frame, m), joints_2d (px),\n"
      "                  landmarks_2d (BlazePose 33, px), contacts {left_heel, left_toe, right_heel,\n"
      "                  right_toe}, pose {rotations, translation} (motion frame, solver/types.h),\n"
      "                  shape, status, joints}: also a motion for `doppel retarget --motion`-style\n"
      "                  readers (io/motion_jsonl.h). A foot point is in contact when within 2 cm of\n"
      "                  where it sits on a flat foot on the floor and slower than 0.2 m/s.\n"
      "  constraints.json (source clips with an object) the joint's contact, a \"3d\" constraint in the\n"
      "                  format of `doppel retarget --constraints`");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace doppel::apps
