// A debug view stage: a body drawn over each frame through the source camera
// (render/body_overlay.h), shaded, as mesh edges or as a skeleton — the fitted source body after
// Fit, or the retargeted target body after Retarget. Frames with no pose pass unchanged; a held
// source pose is drawn in another colour, so the gaps show.
#pragma once

#include <optional>
#include <string>

#include "apps/motion_writers.h"
#include "body/body_model.h"
#include "core/stage.h"
#include "render/body_overlay.h"

namespace doppel::apps {

class BodyOverlayStage : public MapStage {
 public:
  BodyOverlayStage(const body::BodyModel& model, const render::OverlayStyle& style, MotionOf what);
  std::string name() const override { return what_ == MotionOf::source ? "fit-overlay" : "target-overlay"; }
  static StageContract declared(MotionOf what) { return {{motion_field(what)}, {}, true}; }
  StageContract contract() const override { return declared(what_); }
  VideoInfo open(const VideoInfo& in) override;
  void process(FramePacket& packet) override;

 private:
  const body::BodyModel& model_;
  render::OverlayStyle style_;
  MotionOf what_;
  std::optional<Camera> camera_;
  Eigen::VectorXd shape_;
  std::optional<body::ShapedBody> body_;
};

}  // namespace doppel::apps
