// Stages that write each packet's pose to a file as it passes (after Detect): one JSON line per
// frame, or OpenPose-style JSON files. They leave the packet unchanged.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/stage.h"

namespace doppel::apps {

// `--jsonl`: {"frame", "time", "present", "presence", "landmarks": [[x, y, z, visibility,
// presence] × 33], "world": [[x, y, z] × 33]} per line, x, y in pixels, world in metres.
class JsonlPoseWriter : public MapStage {
 public:
  // Throws OutputError naming `path` if it cannot be created.
  explicit JsonlPoseWriter(const std::filesystem::path& path);
  std::string name() const override { return "jsonl"; }
  static StageContract declared() { return {{PacketField::pose}, {}}; }
  StageContract contract() const override { return declared(); }
  void process(FramePacket& packet) override;

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// `--openpose-json`: one io/openpose_json.h file per frame in `dir` (created if missing). The
// file of an image is named after it (`image_stems[frame]`); otherwise after `video_stem` and
// the frame index.
class OpenPoseJsonWriter : public MapStage {
 public:
  OpenPoseJsonWriter(const std::filesystem::path& dir, std::vector<std::string> image_stems,
                     std::string video_stem);
  std::string name() const override { return "openpose-json"; }
  StageContract contract() const override { return {{PacketField::pose}, {}}; }
  void process(FramePacket& packet) override;

 private:
  std::filesystem::path dir_;
  std::vector<std::string> image_stems_;
  std::string video_stem_;
};

}  // namespace doppel::apps
