// `doppel build-target`: the target actor, built offline from photos or a turn-around clip
// (DESIGN §4 step 3): detect the person in every frame, keep up to N views spread around the
// body's vertical axis, fit the shape jointly over them and a pose per view (landmarks and
// silhouettes), deform the rest surface to the silhouettes, carry each view into the body's UV
// space with what it saw, and write NAME.doppel (io/target_file.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/target_views.h"
#include "body/body_model.h"
#include "body/mesh_export.h"
#include "core/error.h"
#include "detect/pose_tracker.h"
#include "io/target_file.h"
#include "render/texture_baking.h"
#include "solver/fit_stage.h"
#include "solver/target_fit.h"
#include "solver/types.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;

struct BuildTargetOptions {
  std::vector<std::string> inputs;
  std::string out;
  int views = 8;
  int texture_size = 1024;
  bool no_deform = false;
  bool quiet = false;
  ConfigOptions config;
};

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), start_(std::chrono::steady_clock::now()) {}
  void operator()(const std::string& line) const {
    if (quiet_) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "build-target [%5.1f s] %s\n", s, line.c_str());
  }

 private:
  bool quiet_;
  std::chrono::steady_clock::time_point start_;
};

// The view's turn about the body's vertical axis, from the fitted root rotation (0 = facing the camera).
double pose_yaw_degrees(const body::Pose& pose) {
  const Eigen::Vector3d forward = body::axis_angle_matrix(pose.data()) * Eigen::Vector3d::UnitZ();
  return std::atan2(forward.x(), forward.z()) * 180 / M_PI;
}

void build(const BuildTargetOptions& o) {
  const Config config = o.config.load();
  const Progress progress(o.quiet);
  fs::path out = o.out;
  if (out.extension() != ".doppel") throw UsageError(o.out + ": the target file's name must end in .doppel");
  if (out.has_parent_path() && !fs::is_directory(out.parent_path()))
    throw UsageError(o.out + ": the folder " + out.parent_path().string() + " does not exist");

  detect::PoseTrackerOptions tracking = detect::pose_tracker_options(config);
  detect::PoseTracker tracker(tracking);
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const solver::CameraOptions camera = solver::fit_stage_options(config, model).camera;

  int skipped = 0;
  std::vector<TargetFrame> frames = choose_target_frames(o.inputs, o.views, tracker, skipped, progress);
  if (frames.empty())
    throw InputError(fmt::format("no person was found in {} ({} frame(s) read)", fmt::join(o.inputs, ", "), skipped));
  progress(fmt::format("{} view(s) chosen", frames.size()));

  std::vector<solver::TargetViewInput> inputs;
  for (const TargetFrame& f : frames)
    inputs.push_back({camera.make(f.image.cols, f.image.rows), f.landmarks, f.landmarks.mask, f.source});
  solver::TargetFitOptions fit_options;
  fit_options.deform = !o.no_deform;
  const solver::TargetFitResult fit = solver::fit_target(model, inputs, fit_options, progress);

  TargetModel target;
  target.name = out.stem().string();
  target.doppel_version = DOPPEL_VERSION;
  target.shape = fit.shape;
  target.stature = fit.stature;
  target.rest_vertices = fit.rest_vertices;
  target.sources = o.inputs;
  target.warnings = fit.warnings;
  for (size_t i = 0; i < frames.size(); ++i) {
    TargetView view;
    view.source = frames[i].source;
    view.image = frames[i].image;
    cv::compare(frames[i].landmarks.mask, 0.5, view.mask, cv::CMP_GT);
    view.camera = inputs[i].camera;
    view.pose = fit.poses[i];
    view.yaw_degrees = pose_yaw_degrees(fit.poses[i]);
    target.views.push_back(std::move(view));
  }
  render::BakeOptions bake;
  bake.texture_size = o.texture_size;
  for (size_t i = 0; i < target.views.size(); ++i) {
    render::bake_view(model, target, target.views[i], bake);
    progress(fmt::format("view {} ({}, yaw {:.0f}°, silhouette IoU {:.3f}) baked", i, target.views[i].source,
                         target.views[i].yaw_degrees, fit.silhouette_iou[i]));
  }
  const std::vector<std::string> unseen = render::bake_median_texture(model, target, bake);
  target.warnings.insert(target.warnings.end(), unseen.begin(), unseen.end());
  if (target.views.size() == 1)
    target.warnings.push_back("one view only: the sides and back it does not show are filled from what it shows");

  body::ShapedBody shaped = model.shape(target.shape);
  shaped.vertices = target.rest_vertices;
  io::write_target(out, target, [&](const fs::path& dir) {
    body::write_gltf(dir / "body.gltf", model, shaped, body::Pose::Zero(), "median_texture.png");
  });
  for (const std::string& w : target.warnings) std::fprintf(stderr, "build-target: warning: %s\n", w.c_str());
  progress(fmt::format("wrote {}: stature {:.3f} m, {} view(s), texture {}²", o.out, target.stature,
                       target.views.size(), o.texture_size));
}

}  // namespace

void add_build_target_command(CLI::App& root) {
  auto opts = std::make_shared<BuildTargetOptions>();
  auto* cmd = root.add_subcommand("build-target", "Build a target actor (NAME.doppel) from photos or a turn-around clip");
  cmd->add_option("-i,--input", opts->inputs,
                  "Photos, folders of photos or videos of the target (repeatable); best: a turn-around clip in an "
                  "A-pose, or photos from several sides")
      ->required();
  cmd->add_option("-o,--out", opts->out, "The target file to write, NAME.doppel (a folder; see below)")->required();
  cmd->add_option("--views", opts->views, "Most reference views to keep, spread around the body's vertical axis")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--texture-size", opts->texture_size, "Side of the UV textures, pixels")
      ->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_flag("--no-deform", opts->no_deform, "Keep the fitted shape's surface (no deformation to the silhouettes)");
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print progress on stderr");
  opts->config.add_to(*cmd);
  cmd->footer(
      "Every frame of every input is searched for the person ([detect]); the best-seen frame of each\n"
      "of --views equal sectors around the body's vertical axis is kept. Photos have no known lens:\n"
      "their camera is [camera]'s (camera.fov, 60° by default). The shape β and a pose per view are\n"
      "fitted to the landmarks and the person masks over all views at once, the surface is deformed\n"
      "toward the silhouettes (clothes, hair), and each view is projected into the body's UV space\n"
      "with a map of what it saw; a median texture over the views fills what the chosen view lacks.\n"
      "A single photo works: what it does not show is filled from what it shows, with a warning.\n\n"
      "NAME.doppel is a folder: manifest.json (shape, stature, sources, warnings, per view its camera\n"
      "and pose, and the size and checksum of every file), body.gltf with median_texture.png (the\n"
      "skinned, textured body: Blender opens it with its armature), rest_vertices.bin and views/\n"
      "(per view the photo, the person mask, the view in UV space and what it saw).");
  cmd->callback([opts] { build(*opts); });
}

}  // namespace doppel::apps
