// The Render stage's configuration ([render], [background]) and the target actor it draws.
#pragma once

#include "body/body_model.h"
#include "core/config.h"
#include "core/target_model.h"
#include "core/video_info.h"
#include "render/render_stage.h"

namespace doppel::apps {

// render.target, read and checked against the body model.
TargetModel load_target(const Config& config, const body::BodyModel& model);

// For an input of `info`'s size. A replacement background (render.background naming an image or a
// video) is opened here: InputError if it cannot be read.
render::RenderStageOptions render_stage_options(const Config& config, const VideoInfo& info);

}  // namespace doppel::apps
