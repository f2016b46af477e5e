// What the commands that run the whole pipeline (`doppel run`, `doppel bench-latency`) share:
// the command-line shortcuts for config keys, the models the configured stages need, the stages
// between source and sink in their order, and the pipeline's options.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "core/config.h"
#include "core/stage.h"
#include "core/target_model.h"
#include "core/video_info.h"
#include "solver/retarget_stage.h"
#include "stream/pipeline.h"

namespace doppel::apps {

// Flags that stand for config keys; empty = not given.
struct StageShortcuts {
  std::string target_shape;  // retarget onto this shape and draw it (run.fit, run.retarget, run.overlay)
  std::string constraints;   // retarget.constraints
  std::string target;        // retarget onto this actor and render it (run.fit, run.retarget, run.render)
  std::string background;    // render.background
  std::string layout;        // render.layout

  void apply(Config& config) const;
};

// Loaded once per command, after the input and output are known good (loading takes a while):
// the body model when run.fit is on, the target actor when run.render is on; or borrowed from a
// caller that runs many pipelines. The stages made from them keep references: keep this alive
// as long as they are.
struct StageModels {
  // Loads what the config's stages need: the body model, then the target; `before_target` runs
  // between the two (where a command may stop if it was interrupted).
  explicit StageModels(const Config& config, const std::function<void()>& before_target = {});
  StageModels(const body::BodyModel& body, const TargetModel& target);
  StageModels(const StageModels&) = delete;
  StageModels& operator=(const StageModels&) = delete;

  const body::BodyModel* body = nullptr;
  const TargetModel* target = nullptr;

 private:
  std::optional<body::BodyModel> own_body_;
  std::optional<TargetModel> own_target_;
};

// The files a run writes beside its output, as stages.
struct StageFiles {
  std::vector<std::string> motion_out;  // --motion-out
  std::string poses_out;                // --poses-out
};

// The stages between source and sink, in order, as the [run] section configures them; `info`: the
// input's format. Throws UsageError naming the settings when a stage's input is not made (the
// chain is checked as stream::Pipeline checks it).
std::vector<std::unique_ptr<Stage>> run_stages(const Config& config, const StageModels& models,
                                               const StageFiles& files, const VideoInfo& info);

// stream.queue_capacity, input.live / input.pace, and the camera ([camera]) for an input described
// by `info`.
stream::PipelineOptions pipeline_options(const Config& config, const VideoInfo& info);

// For reports: end_of_input, error, interrupted, broken_pipe.
const char* end_reason_name(stream::EndReason reason);

}  // namespace doppel::apps
