// `--motion-out`: a stage that writes a motion as it passes, one JSON object per frame
// (FILE.jsonl), or collects it and writes a BVH of the driving skeleton at the end (FILE.bvh:
// body/motion_bvh.h; frames with no pose hold the last one). It writes the fitted source motion
// after Fit, or the retargeted target motion after Retarget. It leaves the packet unchanged.
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "core/stage.h"

namespace doppel::apps {

enum class MotionOf { source, target };
// Where a motion is on the packet: the fitted source's, or the retargeted target's.
inline PacketField motion_field(MotionOf what) {
  return what == MotionOf::source ? PacketField::fit : PacketField::target;
}

// One frame as the JSONL file has it. `pose` is empty where there is none; joints are written in
// the camera frame, `camera_from_motion` turning the motion frame into it.
nlohmann::json motion_record(int64_t frame, double time, const std::string& status, const body::ShapedBody& body,
                             const Eigen::VectorXd& pose, const Eigen::Matrix3d& camera_from_motion);

class MotionWriter : public MapStage {
 public:
  // Throws OutputError naming `path` if it cannot be created, UsageError for another extension.
  MotionWriter(const body::BodyModel& model, const std::filesystem::path& path, MotionOf what = MotionOf::source);
  std::string name() const override { return "motion-out"; }
  // A frame's record names its fit status, also for the target's motion.
  static StageContract declared(MotionOf what) {
    if (what == MotionOf::source) return {{PacketField::fit}, {}};
    return {{PacketField::fit, PacketField::target}, {}};
  }
  StageContract contract() const override { return declared(what_); }
  VideoInfo open(const VideoInfo& in) override;
  void process(FramePacket& packet) override;
  void flush(const Emit& emit) override;

 private:
  void write_jsonl(const FramePacket& packet, const Eigen::VectorXd& pose);

  const body::BodyModel& model_;
  std::filesystem::path path_;
  MotionOf what_;
  bool bvh_ = false;
  double fps_ = 30;
  std::ofstream out_;
  Eigen::VectorXd shape_;                  // of the cached body below
  std::optional<body::ShapedBody> body_;
  std::vector<std::optional<body::Pose>> poses_;  // BVH: every frame's, none where lost
};

}  // namespace doppel::apps
