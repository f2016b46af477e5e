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

// A per-frame failure (a solver diverged, a stage could not use the frame) is recorded here
// and the stream goes on; only errors that make the stream itself unusable end the run. No
// person in view is not a failure: it is a pose that is not present.
enum class PacketStatus { ok, failed };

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
};

using PacketPtr = std::unique_ptr<FramePacket>;

}  // namespace doppel
