#include "detect/detect_stage.h"

#include <utility>

#include <fmt/format.h>

namespace doppel::detect {

DetectStageOptions detect_stage_options(const Config& config) {
  DetectStageOptions o;
  o.tracker = pose_tracker_options(config);
  if (config.get_bool("detect.smoothing")) {
    OneEuroOptions s;
    s.min_cutoff = config.get_double("detect.smoothing_min_cutoff", 1e-6, 1e3);
    s.beta = config.get_double("detect.smoothing_beta", 0.0, 1e6);
    s.derivative_cutoff = config.get_double("detect.smoothing_derivative_cutoff", 1e-6, 1e3);
    o.smoothing = s;
  }
  return o;
}

DetectStage::DetectStage(const DetectStageOptions& options)
    : tracker_(options.tracker), min_presence_(options.tracker.min_presence) {
  if (options.smoothing) smoother_.emplace(*options.smoothing);
}

VideoInfo DetectStage::open(const VideoInfo& in) {
  if (in.width > 0 && in.height > 0) tracker_.warm_up({in.width, in.height});
  return in;
}

void DetectStage::process(FramePacket& packet) {
  PoseResult result = tracker_.process(packet.image);
  if (smoother_) smoother_->apply(result, packet.pts);
  if (!result.found) {
    packet.mark(PacketStatus::no_person, "detect: no person in view");
  } else if (!result.present) {
    packet.mark(PacketStatus::pose_failed,
                fmt::format("detect: a person was found but not their landmarks (presence {} < "
                            "detect.min_presence {})",
                            result.presence, min_presence_));
  }
  // The region is tracking state of this stage; downstream needs only the landmarks.
  packet.pose = std::move(static_cast<PoseLandmarks&>(result));
}

}  // namespace doppel::detect
