// The Render stage (DESIGN §1, §4 step 5): the retargeted target body drawn into the source scene.
// Per packet: the background model learns the frame's unoccluded pixels; the source actor's region
// (its mask, dilated) is replaced by the clean plate; the target, posed by the Retarget stage, is
// ray cast (render/ray_caster.h), textured from its reference views (render/view_texturing.h) and
// composited over it. Frames without a target pose show the clean background.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/stage.h"
#include "core/target_model.h"
#include "render/clean_plate.h"
#include "render/hit_buffer.h"
#include "render/ray_caster.h"
#include "render/view_texturing.h"

namespace doppel::render {

enum class BackgroundMode {
  inpainted,    // the source scene with the actor removed (clean plate)
  source,       // the source frame as it is (the target drawn over the actor)
  replacement,  // frames from `replacement` (an image or a video, resized to the output)
};

enum class Layout { output, side_by_side };

struct RenderStageOptions {
  BackgroundMode background = BackgroundMode::inpainted;
  // The replacement background for frame `index`, BGR of any size (BackgroundMode::replacement).
  std::function<cv::Mat(int64_t index)> replacement;
  Layout layout = Layout::output;
  CleanPlateOptions plate;
  ViewTexturingOptions texturing;
  int threads = 2;  // ray casting
};

class RenderStage : public MapStage {
 public:
  RenderStage(const body::BodyModel& model, const TargetModel& target, RenderStageOptions options);
  ~RenderStage() override;
  std::string name() const override { return "render"; }
  // Draws the target where Retarget posed it, through the source camera (its distortion is not
  // rendered); Detect's person mask, where there is one, tells the clean plate what to replace.
  static StageContract declared() {
    return {{PacketField::target}, {PacketField::target_layer}, true};
  }
  StageContract contract() const override { return declared(); }
  VideoInfo open(const VideoInfo& in) override;
  void process(FramePacket& packet) override;

 private:
  void warm_up();
  cv::Mat background(const FramePacket& packet);

  const body::BodyModel& model_;
  RenderStageOptions options_;
  Camera camera_;            // the run's, from open()
  body::ShapedBody target_;  // β_t's rig with the target's deformed rest surface
  RayCaster caster_;
  ViewTexturer texturer_;
  std::optional<CleanPlate> plate_;
  HitBuffer hits_;
};

}  // namespace doppel::render
