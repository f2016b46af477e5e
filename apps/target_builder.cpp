#include "apps/target_builder.h"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <opencv2/imgproc.hpp>

#include "apps/target_views.h"
#include "body/mesh_export.h"
#include "body/shape_fit.h"
#include "core/error.h"
#include "detect/pose_tracker.h"
#include "io/target_file.h"
#include "render/texture_baking.h"
#include "solver/fit_stage.h"
#include "solver/target_fit.h"
#include "solver/types.h"

namespace doppel::apps {
namespace {

// The view's turn about the body's vertical axis, from the fitted root rotation (0 = facing the camera).
double pose_yaw_degrees(const body::Pose& pose) {
  const Eigen::Vector3d forward = body::axis_angle_matrix(pose.data()) * Eigen::Vector3d::UnitZ();
  return std::atan2(forward.x(), forward.z()) * 180 / M_PI;
}

}  // namespace

TargetModel build_target_model(const body::BodyModel& model, const Config& config, const TargetBuildOptions& options,
                               const std::function<void(const std::string&)>& progress) {
  detect::PoseTrackerOptions tracking = detect::pose_tracker_options(config);
  detect::PoseTracker tracker(tracking);
  const CameraOptions camera = camera_options(config);
  if (!std::isnan(options.stature)) body::shape_of_stature(model, options.stature);  // before the long part

  int skipped = 0;
  std::vector<TargetFrame> frames = choose_target_frames(options.inputs, options.views, tracker, skipped, progress);
  if (frames.empty())
    throw InputError(fmt::format("no person was found in {} ({} frame(s) read)", fmt::join(options.inputs, ", "), skipped));
  progress(fmt::format("{} view(s) chosen", frames.size()));

  std::vector<solver::TargetViewInput> inputs;
  for (const TargetFrame& f : frames)
    inputs.push_back({camera.make(f.image.cols, f.image.rows), f.landmarks, f.landmarks.full_mask(f.image.size()), f.source});
  solver::TargetFitOptions fit_options;
  fit_options.deform = options.deform;
  fit_options.stature = options.stature;
  const solver::TargetFitResult fit = solver::fit_target(model, inputs, fit_options, progress);

  TargetModel target;
  target.name = options.name;
  target.doppel_version = DOPPEL_VERSION;
  target.shape = fit.shape;
  target.stature = fit.stature;
  target.rest_vertices = fit.rest_vertices;
  target.sources = options.inputs;
  target.warnings = fit.warnings;
  for (size_t i = 0; i < frames.size(); ++i) {
    TargetView view;
    view.source = frames[i].source;
    view.image = frames[i].image;
    cv::compare(inputs[i].mask, 127, view.mask, cv::CMP_GT);
    view.camera = inputs[i].camera;
    view.pose = fit.poses[i];
    view.yaw_degrees = pose_yaw_degrees(fit.poses[i]);
    target.views.push_back(std::move(view));
  }
  render::BakeOptions bake;
  bake.texture_size = options.texture_size;
  for (size_t i = 0; i < target.views.size(); ++i) {
    render::bake_view(model, target, target.views[i], bake);
    progress(fmt::format("view {} ({}, yaw {:.0f}°, silhouette IoU {:.3f}) baked", i, target.views[i].source,
                         target.views[i].yaw_degrees, fit.silhouette_iou[i]));
  }
  const std::vector<std::string> unseen = render::bake_median_texture(model, target, bake);
  target.warnings.insert(target.warnings.end(), unseen.begin(), unseen.end());
  if (target.views.size() == 1)
    target.warnings.push_back("one view only: the sides and back it does not show are filled from what it shows");

  return target;
}

void write_target_model(const std::filesystem::path& path, const body::BodyModel& model, const TargetModel& target) {
  body::ShapedBody shaped = model.shape(target.shape);
  shaped.vertices = target.rest_vertices;
  io::write_target(path, target, [&](const std::filesystem::path& dir) {
    body::write_gltf(dir / "body.gltf", model, shaped, body::Pose::Zero(), "median_texture.png");
  });
}

}  // namespace doppel::apps
