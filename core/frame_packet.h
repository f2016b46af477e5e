// The unit that travels the pipeline: one source frame, what each stage made of it, and when.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/body_fit.h"
#include "core/pose_landmarks.h"
#include "core/target_body.h"

namespace doppel {

// What became of a frame, one reason per packet, counted by reason in the run's stats. A per-frame
// failure (a solve that failed, a pose that could not be drawn) is recorded here and the stream
// goes on; only errors that make the stream itself unusable end the run. The first stage to meet
// a problem names it (FramePacket::mark): what later stages miss follows from it.
enum class PacketStatus {
  ok,
  no_person,    // no one in view: not a failure, counted apart
  pose_failed,  // a person was found but their landmarks were not (Detect)
  fit_failed,   // the body could not be fitted to the landmarks (Fit): the last pose held, or none
  render_failed,  // the target could not be drawn (Render): the frame shows the background
};
inline constexpr size_t kPacketStatuses = 5;
// "ok", "no_person", "pose_failed", "fit_failed", "render_failed": the stats' keys.
const char* packet_status_name(PacketStatus status);

// The packet's fields a stage may write for later ones (StageContract).
enum class PacketField {
  pose,          // FramePacket::pose, Detect's
  fit,           // FramePacket::fit, Fit's
  target,        // FramePacket::target, Retarget's
  target_layer,  // FramePacket::target_layer, target_depth and target_area, Render's
};
// For messages: "the person's landmarks (pose)", ...
const char* packet_field_description(PacketField field);

// Time a packet spent in one stage, on the steady clock (see core/clock.h). The gap between
// one stage's `end_ns` and the next one's `start_ns` is the queue hop.
struct StageTiming {
  int stage = 0;        // index into the pipeline's stage list (0 = source)
  int64_t start_ns = 0; // the stage received the packet
  int64_t end_ns = 0;   // the stage handed it on
};

struct FramePacket {
  int64_t index = 0;      // 0-based position among the frames the source delivered
  double pts = 0.0;       // presentation time in seconds, from the source
  int64_t capture_ns = 0; // steady-clock time the frame was captured or read
  cv::Mat image;          // BGR, 8 bits per channel
  std::optional<PoseLandmarks> pose;  // set by Detect; present = false when no one is in view
  std::optional<BodyFit> fit;         // set by Fit
  std::optional<TargetBody> target;   // set by Retarget
  // Set by Render where the target was drawn, both over `target_area` (the body's box): its BGRA
  // layer (alpha = coverage) and its camera-frame depth in metres (+inf where the target is not).
  cv::Mat target_layer;
  cv::Mat target_depth;
  cv::Rect target_area;
  PacketStatus status = PacketStatus::ok;
  std::string status_message;
  std::vector<StageTiming> timings;

  // Records why this frame is not ok, unless an earlier stage already did.
  void mark(PacketStatus why, std::string message) {
    if (status != PacketStatus::ok) return;
    status = why;
    status_message = std::move(message);
  }
};

using PacketPtr = std::unique_ptr<FramePacket>;

}  // namespace doppel
