#include "apps/body_overlay_stage.h"

#include "core/frames.h"
#include "solver/types.h"

namespace doppel::apps {

BodyOverlayStage::BodyOverlayStage(const body::BodyModel& model, const render::OverlayStyle& style,
                                   MotionOf what)
    : model_(model), style_(style), what_(what) {}

VideoInfo BodyOverlayStage::open(const VideoInfo& in) {
  camera_ = in.require_camera(name());
  return in;
}

void BodyOverlayStage::process(FramePacket& packet) {
  if (packet.image.empty()) return;
  const bool source = what_ == MotionOf::source;
  const Eigen::VectorXd& pose = source ? packet.fit->pose : packet.target->pose;
  const Eigen::VectorXd& shape = source ? packet.fit->shape : packet.target->shape;
  if (pose.size() == 0) return;
  if (!body_ || shape_ != shape) {
    body_ = model_.shape(shape);
    shape_ = shape;
  }
  render::OverlayStyle style = style_;
  if (packet.fit && packet.fit->status == FitStatus::held) style.colour = {160, 160, 160};
  const render::CameraBody posed =
      render::pose_in_camera(model_, *body_, body::Pose(pose), camera_from_motion());
  render::draw_body(packet.image, *camera_, model_.mesh(), posed, style);
}

}  // namespace doppel::apps
