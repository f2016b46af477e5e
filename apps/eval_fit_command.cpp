// `doppel eval-fit`: synthesise landmarks from a motion, fit them through the live Fit stage and
// report how close the fitted motion is to the truth (eval/fit_evaluation.h).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/report_file.h"
#include "body/body_model.h"
#include "body/bvh_retarget.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "eval/fit_evaluation.h"
#include "io/bvh.h"

namespace doppel::apps {
namespace {

struct EvalFitOptions {
  std::string motion, shape, report;
  double noise_px = 0, noise_world_cm = 0, dropout = 0;
  double fov = 0;
  double fps = 30;
  int width = 1280, height = 720;
  eval::Staging staging;
  uint32_t seed = 1;
  bool quiet = false;
  ConfigOptions config;
};

void run(const EvalFitOptions& o) {
  Config config = o.config.load();
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const Eigen::VectorXd beta = o.shape.empty() ? model.shapes().defaults() : body::parse_shape(model.shapes(), o.shape);
  const body::ShapedBody actor = model.shape(beta);
  const io::Bvh bvh = io::read_bvh(o.motion);
  if (bvh.frame_count() < 2) throw InputError(o.motion + ": fewer than 2 frames");
  const body::BvhRetarget drive(bvh, actor, o.motion);
  std::vector<body::Pose> poses;
  for (int f = 0; f < bvh.frame_count(); ++f) poses.push_back(drive.pose(f));

  eval::FitEvalOptions options;
  options.staging = o.staging;
  options.noise = {o.noise_px, o.noise_world_cm / 100, o.dropout, o.seed};
  options.fps = o.fps;
  options.width = o.width;
  options.height = o.height;
  options.stage = solver::fit_stage_options(config, model);
  options.camera = camera_options(config);
  if (o.fov > 0) {
    options.camera = {};
    options.camera.fov_degrees = o.fov;
  }
  const eval::FitEvalReport report = eval::evaluate_fit(model, actor, poses, 1 / bvh.frame_time, options);
  if (!o.quiet) std::fprintf(stderr, "%s", report.summary().c_str());
  if (!o.report.empty()) {
    nlohmann::json j = report.to_json();
    j["motion"] = o.motion;
    j["actor_shape"] = o.shape.empty() ? "defaults" : o.shape;
    j["noise"] = {{"pixels", o.noise_px}, {"world_cm", o.noise_world_cm}, {"dropout", o.dropout}, {"seed", o.seed}};
    j["camera"] = {{"width", o.width},
                   {"height", o.height},
                   {"fps", o.fps},
                   {"horizontal_fov_degrees",
                    options.camera.make(o.width, o.height).horizontal_fov_degrees()}};
    j["staging"] = {{"distance_m", o.staging.distance}, {"camera_height_m", o.staging.camera_height},
                    {"yaw_degrees", o.staging.yaw_degrees}};
    write_report(o.report, j);
  }
}

}  // namespace

void add_eval_fit_command(CLI::App& root) {
  auto opts = std::make_shared<EvalFitOptions>();
  auto* cmd = root.add_subcommand(
      "eval-fit", "Fit synthetic landmarks of a known motion through the live Fit stage and report the error");
  cmd->add_option("--motion", opts->motion, "BVH motion the synthetic actor performs")->required();
  cmd->add_option("--shape", opts->shape, "The actor's shape (name=value,... or a TOML file; see `doppel body --help`)");
  cmd->add_option("--noise-px", opts->noise_px, "Gaussian noise on the image landmarks, pixels")->check(CLI::NonNegativeNumber);
  cmd->add_option("--noise-world-cm", opts->noise_world_cm, "Gaussian noise on the world landmarks, centimetres")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--dropout", opts->dropout, "Probability that a landmark is missing")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--fov", opts->fov, "Horizontal field of view of the camera, degrees (default: camera.fov)")
      ->check(CLI::Range(1.0, 179.0));
  cmd->add_option("--fps", opts->fps, "Frame rate of the synthetic stream (the motion is resampled)")->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--width", opts->width, "Image width, pixels")->capture_default_str()->check(CLI::Range(16, 16384));
  cmd->add_option("--height", opts->height, "Image height, pixels")->capture_default_str()->check(CLI::Range(16, 16384));
  cmd->add_option("--distance", opts->staging.distance, "Distance of the motion's mean hip position from the camera, metres")->capture_default_str()
      ->check(CLI::Range(0.5, 100.0));
  cmd->add_option("--camera-height", opts->staging.camera_height, "Camera height above the floor, metres")->capture_default_str();
  cmd->add_option("--yaw", opts->staging.yaw_degrees, "Turn of the motion about the vertical, degrees (0: facing the camera)")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed of the noise")->capture_default_str();
  cmd->add_option("--report", opts->report, "Write the figures as JSON");
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print the summary on stderr");
  opts->config.add_to(*cmd);
  cmd->footer(
      "The actor plays the motion in front of a static pinhole camera; its BlazePose-33 landmarks (image\n"
      "and hip-centred metric) are computed from the posed body model, noised, dropped, and fed through\n"
      "the Fit stage as the Detect stage would ([camera] and [fit] of the configuration apply). Reported:\n"
      "MPJPE (hip-centred, cm, mean and p95), root position and depth error, jitter (mean joint\n"
      "acceleration) of truth and fit, the frozen shape's stature and worst limb bone error, and the\n"
      "Fit stage's time per frame. Self-occlusion is not simulated.");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace doppel::apps
