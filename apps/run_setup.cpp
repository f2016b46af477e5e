#include "apps/run_setup.h"

#include "apps/body_overlay_stage.h"
#include "apps/motion_writers.h"
#include "apps/pose_overlay.h"
#include "apps/render_options.h"
#include "apps/user_constraints_file.h"
#include "core/error.h"
#include "detect/detect_stage.h"
#include "render/render_stage.h"
#include "solver/fit_stage.h"
#include "solver/retarget_stage.h"

namespace doppel::apps {

namespace {

render::OverlayStyle overlay_style(const Config& config) {
  render::OverlayStyle style;
  const std::string mode = config.get_choice("view.fit", {"shaded", "wireframe", "skeleton"});
  style.mode = mode == "shaded"      ? render::OverlayMode::shaded
               : mode == "wireframe" ? render::OverlayMode::wireframe
                                     : render::OverlayMode::skeleton;
  style.opacity = config.get_double("view.opacity", 0, 1);
  return style;
}

}  // namespace

void StageShortcuts::apply(Config& config) const {
  if (!target_shape.empty()) {
    config.set("run.fit=true");
    config.set("run.retarget=true");
    if (config.get_string("run.overlay") == "none") config.set("run.overlay=target");
    config.set("retarget.target_shape=" + target_shape);
  }
  if (!constraints.empty()) config.set("retarget.constraints=" + constraints);
  if (!target.empty()) {
    config.set("run.fit=true");
    config.set("run.retarget=true");
    config.set("run.render=true");
    config.set("render.target=" + target);
  }
  if (!background.empty()) config.set("render.background=" + background);
  if (!layout.empty()) config.set("render.layout=" + layout);
}

StageModels::StageModels(const Config& config, const std::function<void()>& before_target) {
  if (config.get_bool("run.fit")) body = &own_body_.emplace(body::BodyModel::load(body::BodyModel::default_dir()));
  if (before_target) before_target();
  // Without the body model run_stages refuses run.render (it needs run.fit) with a clearer message.
  if (config.get_bool("run.render") && body) target = &own_target_.emplace(load_target(config, *body));
}

StageModels::StageModels(const body::BodyModel& body, const TargetModel& target) : body(&body), target(&target) {}

std::vector<std::unique_ptr<Stage>> run_stages(const Config& config, const StageModels& models,
                                               const std::vector<std::string>& motion_out, const VideoInfo& info,
                                               const RunHooks& hooks) {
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
  const body::BodyModel& model = *models.body;
  const solver::FitStageOptions options = solver::fit_stage_options(config, model);
  stages.push_back(std::make_unique<solver::FitStage>(model, options));
  if (retarget) {
    solver::RetargetStageOptions r = solver::retarget_stage_options(config, model);
    if (render) r.target_shape = models.target->shape;
    if (const std::string file = config.get_string("retarget.constraints"); !file.empty())
      r.constraints = load_user_constraints(file, fps, -1, solver::camera_from_motion().transpose());
    // The observer is made before the stage it reports: it finds the stage through this.
    auto stage = std::make_shared<const solver::RetargetStage*>(nullptr);
    if (hooks.retarget_observer)
      r.observer = [observer = hooks.retarget_observer, stage](const solver::SourceFrame& s,
                                                               const solver::RetargetedFrame& t,
                                                               const Eigen::Vector3d& up) { observer(**stage, s, t, up); };
    auto retarget_stage = std::make_unique<solver::RetargetStage>(model, r);
    *stage = retarget_stage.get();
    stages.push_back(std::move(retarget_stage));
  }
  const MotionOf what = retarget ? MotionOf::target : MotionOf::source;
  for (const std::string& path : motion_out) stages.push_back(std::make_unique<MotionWriter>(model, path, what));
  if (overlay == "fit" || overlay == "target")
    stages.push_back(std::make_unique<BodyOverlayStage>(model, options.camera, overlay_style(config),
                                                        overlay == "fit" ? MotionOf::source : MotionOf::target));
  if (render)
    stages.push_back(std::make_unique<render::RenderStage>(
        model, *models.target, render_stage_options(config, options.camera.make(info.width, info.height))));
  return stages;
}

stream::PipelineOptions pipeline_options(const Config& config, const VideoInfo& info) {
  stream::PipelineOptions options;
  options.queue_capacity = static_cast<size_t>(config.get_int("stream.queue_capacity", 1, 1024));
  const std::string live = config.get_choice("input.live", {"auto", "true", "false"});
  options.drop_when_full = live == "auto" ? info.live : live == "true";
  options.pace = config.get_bool("input.pace");
  return options;
}

const char* end_reason_name(stream::EndReason reason) {
  switch (reason) {
    case stream::EndReason::end_of_input: return "end_of_input";
    case stream::EndReason::error: return "error";
    case stream::EndReason::interrupted: return "interrupted";
    case stream::EndReason::broken_pipe: return "broken_pipe";
  }
  return "unknown";
}

}  // namespace doppel::apps
