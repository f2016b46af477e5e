#include "apps/run_setup.h"

#include <fmt/format.h>

#include "apps/body_overlay_stage.h"
#include "apps/motion_writers.h"
#include "apps/pose_overlay.h"
#include "apps/pose_writers.h"
#include "apps/render_options.h"
#include "apps/user_constraints_file.h"
#include "core/error.h"
#include "core/frames.h"
#include "detect/detect_stage.h"
#include "render/render_stage.h"
#include "solver/fit_stage.h"
#include "solver/retarget_stage.h"
#include "stream/stage_chain.h"

namespace doppel::apps {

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
  // Without the body model (run.fit off) run_stages refuses run.render, naming the setting it
  // needs.
  if (config.get_bool("run.render") && body) target = &own_target_.emplace(load_target(config, *body));
}

StageModels::StageModels(const body::BodyModel& body, const TargetModel& target) : body(&body), target(&target) {}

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

// What makes each field, as the user sets it.
const char* setting_that_writes(PacketField field) {
  switch (field) {
    case PacketField::pose:
      return "run.detect = true";
    case PacketField::fit:
      return "run.fit = true";
    case PacketField::target:
      return "run.retarget = true";
    case PacketField::target_layer:
      return "run.render = true";
  }
  return "?";
}

// The stages the settings ask for, in the pipeline's order, each with the setting that asked for it
// and its contract; made only once the chain holds (the later stages need the models that only a
// whole chain loads).
class StagePlan {
 public:
  void add(std::string setting, StageContract contract,
           std::function<std::unique_ptr<Stage>()> make) {
    steps_.push_back({std::move(setting), std::move(contract), std::move(make)});
  }
  // UsageError naming the setting that asked for a stage and the one its input needs.
  // The run always has a camera (pipeline_options builds it), so a gap is a field not written.
  std::vector<std::unique_ptr<Stage>> make() const {
    std::vector<StageContract> chain;
    for (const Step& s : steps_) chain.push_back(s.contract);
    if (const auto gap = stream::find_gap(chain, true)) {
      const Step& s = steps_[gap->stage];
      throw UsageError(fmt::format("{} reads {}: it needs {}", s.setting,
                                   packet_field_description(*gap->field),
                                   setting_that_writes(*gap->field)));
    }
    std::vector<std::unique_ptr<Stage>> stages;
    for (const Step& s : steps_) stages.push_back(s.make());
    return stages;
  }

 private:
  struct Step {
    std::string setting;
    StageContract contract;
    std::function<std::unique_ptr<Stage>()> make;
  };
  std::vector<Step> steps_;
};

}  // namespace

std::vector<std::unique_ptr<Stage>> run_stages(const Config& config, const StageModels& models,
                                               const StageFiles& files, const VideoInfo& info) {
  const std::string overlay = config.get_choice("run.overlay", {"none", "pose", "fit", "target"});
  const bool retarget = config.get_bool("run.retarget");
  StagePlan plan;
  if (config.get_bool("run.detect"))
    plan.add("run.detect = true", detect::DetectStage::declared(), [&] {
      return std::make_unique<detect::DetectStage>(detect::detect_stage_options(config));
    });
  if (!files.poses_out.empty())
    plan.add("--poses-out", JsonlPoseWriter::declared(),
             [&] { return std::make_unique<JsonlPoseWriter>(files.poses_out); });
  if (overlay == "pose")
    plan.add("run.overlay = \"pose\"", PoseOverlay::declared(),
             [] { return std::make_unique<PoseOverlay>(); });
  if (config.get_bool("run.fit"))
    plan.add("run.fit = true", solver::FitStage::declared(), [&] {
      return std::make_unique<solver::FitStage>(*models.body,
                                                solver::fit_stage_options(config, *models.body));
    });
  if (retarget)
    plan.add("run.retarget = true", solver::RetargetStage::declared(), [&] {
      solver::RetargetStageOptions r = solver::retarget_stage_options(config, *models.body);
      if (models.target) r.target_shape = models.target->shape;
      if (const std::string file = config.get_string("retarget.constraints"); !file.empty())
        r.constraints =
            load_user_constraints(file, info.fps.value(), -1, camera_from_motion().transpose());
      return std::make_unique<solver::RetargetStage>(*models.body, r);
    });
  const MotionOf what = retarget ? MotionOf::target : MotionOf::source;
  for (const std::string& path : files.motion_out)
    plan.add("--motion-out", MotionWriter::declared(what),
             [&, path] { return std::make_unique<MotionWriter>(*models.body, path, what); });
  if (overlay == "fit" || overlay == "target") {
    const MotionOf drawn = overlay == "fit" ? MotionOf::source : MotionOf::target;
    plan.add(fmt::format("run.overlay = \"{}\"", overlay), BodyOverlayStage::declared(drawn),
             [&, drawn] {
               return std::make_unique<BodyOverlayStage>(*models.body, overlay_style(config),
                                                         drawn);
             });
  }
  if (config.get_bool("run.render"))
    plan.add("run.render = true", render::RenderStage::declared(), [&] {
      return std::make_unique<render::RenderStage>(*models.body, *models.target,
                                                   render_stage_options(config, info));
    });
  return plan.make();
}

stream::PipelineOptions pipeline_options(const Config& config, const VideoInfo& info) {
  stream::PipelineOptions options;
  options.queue_capacity = static_cast<size_t>(config.get_int("stream.queue_capacity", 1, 1024));
  const std::string live = config.get_choice("input.live", {"auto", "true", "false"});
  options.drop_when_full = live == "auto" ? info.live : live == "true";
  options.pace = config.get_bool("input.pace");
  options.camera = camera_options(config).make(info.width, info.height);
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
