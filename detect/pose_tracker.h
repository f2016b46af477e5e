// One person's BlazePose landmarks, world landmarks and mask, frame after frame (no threads).
// The first frame, and any frame after the person was lost, runs the detector and, of the people
// it finds, follows the one detect.person picks (person_policy.h); while the landmark model keeps
// reporting presence ≥ min_presence, each frame's region comes from the previous frame's
// auxiliary landmarks and the detector is skipped, as in MediaPipe's pose graph.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/config.h"
#include "detect/inference.h"
#include "detect/person_policy.h"
#include "detect/pose_detector.h"
#include "detect/pose_landmarker.h"
#include "detect/pose_result.h"

namespace doppel::detect {

struct PoseTrackerOptions {
  Backend backend = Backend::opencv;  // always built in; pose_tracker_options() resolves "auto"
  int threads = 1;
  std::string model = "full";        // lite | full | heavy
  float min_detection_score = 0.5f;  // detections below are ignored
  float min_presence = 0.5f;         // below, the person counts as lost and is re-detected
  PersonPolicy person = PersonPolicy::tracked;  // whom to follow when several are detected
  std::filesystem::path models;      // folder of the .onnx files
};

// The [detect] section of `config`, with models from the cache (cache_dir()).
PoseTrackerOptions pose_tracker_options(const Config& config);

class PoseTracker {
 public:
  explicit PoseTracker(const PoseTrackerOptions& options);
  // `bgr` must be a non-empty 8-bit, 3-channel image (InputError otherwise).
  PoseResult process(const cv::Mat& bgr);
  // Forgets the person: the next frame runs the detector and chooses afresh.
  void reset() {
    roi_.reset();
    last_roi_.reset();
  }
  bool tracking() const { return roi_.has_value(); }
  // Runs the detector and the landmark model twice each on a black `size` frame, leaving the
  // tracking state as it was: onnxruntime's first two runs of a model are the slow ones (the full
  // landmark model: 48 and 58 ms, then 11 ms, at 1080p on the 2-core machine).
  void warm_up(cv::Size size);

 private:
  PoseResult landmarks(const cv::Mat& bgr, const RotatedRoi& roi);

  PoseTrackerOptions options_;
  PoseDetector detector_;
  PoseLandmarker landmarker_;
  std::optional<RotatedRoi> roi_;       // where to look next; none: run the detector
  std::optional<RotatedRoi> last_roi_;  // where the followed person was last seen
};

}  // namespace doppel::detect
