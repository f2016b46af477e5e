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

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/target_builder.h"
#include "body/body_model.h"
#include "core/error.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;

struct BuildTargetOptions {
  std::vector<std::string> inputs;
  std::string out;
  int views = 8;
  int texture_size = 1024;
  bool no_deform = false;
  double stature = 0;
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

void build(const BuildTargetOptions& o) {
  const Config config = o.config.load();
  const Progress progress(o.quiet);
  fs::path out = o.out;
  if (out.extension() != ".doppel") throw UsageError(o.out + ": the target file's name must end in .doppel");
  if (out.has_parent_path() && !fs::is_directory(out.parent_path()))
    throw UsageError(o.out + ": the folder " + out.parent_path().string() + " does not exist");
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const TargetBuildOptions options{o.inputs, out.stem().string(), o.views, o.texture_size, !o.no_deform,
                                   o.stature > 0 ? o.stature : std::nan("")};
  const TargetModel target = build_target_model(model, config, options, progress);
  write_target_model(out, model, target);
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
  cmd->add_option("--stature", opts->stature,
                  "The target's height in metres, soles to crown, if known. Photos show a body only up to "
                  "scale, so without it the target is of about average size (1.7 m)")
      ->check(CLI::Range(0.5, 2.5));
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
