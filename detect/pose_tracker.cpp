#include "detect/pose_tracker.h"

#include "core/error.h"
#include "detect/model_files.h"

namespace doppel::detect {

PoseTrackerOptions pose_tracker_options(const Config& config) {
  PoseTrackerOptions o;
  o.backend = parse_backend(config.get_choice("detect.backend", {"auto", "onnxruntime", "opencv"}));
  o.threads = int(config.get_int("detect.threads", 1, 64));
  o.model = config.get_choice("detect.model", {"lite", "full", "heavy"});
  o.min_detection_score = float(config.get_double("detect.min_detection_score", 0.0, 1.0));
  o.min_presence = float(config.get_double("detect.min_presence", 0.0, 1.0));
  o.person = parse_person_policy(config.get_choice("detect.person", {"largest", "center", "tracked"}));
  o.models = models_dir(cache_dir());
  return o;
}

PoseTracker::PoseTracker(const PoseTrackerOptions& options)
    : options_(options),
      detector_(options.backend, options.models, options.threads, options.min_detection_score),
      landmarker_(options.backend, options.models, options.threads, options.model) {}

PoseResult PoseTracker::landmarks(const cv::Mat& bgr, const RotatedRoi& roi) {
  LandmarkOutput out = landmarker_.run(bgr, roi);
  out.pose.found = true;
  out.pose.present = out.pose.presence >= options_.min_presence;
  if (out.pose.present) {
    roi_ = out.next;
    last_roi_ = out.next;
  } else {
    roi_.reset();
  }
  return std::move(out.pose);
}

void PoseTracker::warm_up(cv::Size size) {
  const cv::Mat black(size, CV_8UC3, cv::Scalar::all(0));
  const RotatedRoi centre{{size.width / 2.0f, size.height / 2.0f}, static_cast<float>(std::min(size.width, size.height)), 0};
  for (int run = 0; run < 2; ++run) {
    detector_.detect(black);
    landmarker_.run(black, centre);
  }
}

PoseResult PoseTracker::process(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw InputError("pose tracker needs a non-empty 8-bit BGR image");
  if (roi_) {
    PoseResult tracked = landmarks(bgr, *roi_);
    if (tracked.present) return tracked;
  }
  // Lost (or never found): look for the person in this same frame rather than the next.
  std::vector<Detection> found = detector_.detect(bgr);
  if (found.empty()) return {};
  const size_t chosen = choose_person(found, options_.person, bgr.size(), last_roi_);
  return landmarks(bgr, detection_roi(found[chosen]));
}

}  // namespace doppel::detect
