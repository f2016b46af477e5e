// The Detect stage (DESIGN.md §1): the BlazePose tracker on each packet's image, optionally
// smoothed over time, stored as the packet's pose. A frame with no person is a normal frame
// (pose.present = false, status no_person, not a failure); one where a person was found but their
// landmarks were not is marked pose_failed. The stream goes on.
#pragma once

#include <optional>
#include <string>

#include "core/config.h"
#include "core/stage.h"
#include "detect/one_euro_filter.h"
#include "detect/pose_tracker.h"

namespace doppel::detect {

struct DetectStageOptions {
  PoseTrackerOptions tracker;
  std::optional<OneEuroOptions> smoothing;  // none: each frame's raw landmarks
};

// The [detect] section of `config` (detect.smoothing and its filter parameters included).
DetectStageOptions detect_stage_options(const Config& config);

class DetectStage : public MapStage {
 public:
  explicit DetectStage(const DetectStageOptions& options);
  std::string name() const override { return "detect"; }
  static StageContract declared() { return {{}, {PacketField::pose}}; }
  StageContract contract() const override { return declared(); }
  // Runs both models once on a blank frame of the stream's size: their first inference costs
  // 100–150 ms more than the next ones, which a live stream would pay in dropped frames.
  VideoInfo open(const VideoInfo& in) override;
  void process(FramePacket& packet) override;

 private:
  PoseTracker tracker_;
  std::optional<PoseSmoother> smoother_;
  float min_presence_;
};

}  // namespace doppel::detect
