// The benchmark's files (the layout `doppel synth --help` documents): per clip a folder with
// video.mkv and mask.mkv (lossless FFV1; the mask's three channels are equal, 255 = person),
// camera.json and truth.jsonl; JSON files written whole.
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/pose_landmarks.h"
#include "eval/synth_scene.h"
#include "io/simple_sinks.h"
#include "solver/types.h"

namespace doppel::eval {

// `json` pretty-printed into `path`; OutputError naming it when it cannot be written.
void write_json_file(const std::filesystem::path& path, const nlohmann::json& json);

// camera.json: the intrinsics, the floor and the wall planes (a normal toward the camera's side
// and a point) and the objects, all in the camera frame.
nlohmann::json camera_json(const Camera& camera, const Scene& scene, const std::vector<SceneObject>& objects);

// One line of truth.jsonl. It is also a line of io/motion_jsonl.h's format (time, status,
// shape, pose in the motion frame, joints in the camera frame, contacts), so that
// io::read_motion_jsonl reads a clip's truth as a motion.
nlohmann::json truth_line(int64_t frame, double fps, const body::ShapedBody& body, const body::Pose& pose,
                          const std::array<Eigen::Vector3d, body::kJointCount>& camera_joints, const Camera& camera,
                          const PoseLandmarks& landmarks, const solver::FootContacts& contacts);

class ClipWriter {
 public:
  // Creates `dir` and writes camera.json; OutputError when it cannot.
  ClipWriter(const std::filesystem::path& dir, const Camera& camera, double fps, const nlohmann::json& camera_file);
  void write(const cv::Mat3b& image, const cv::Mat1b& mask, const nlohmann::json& truth);
  void close();

 private:
  std::filesystem::path dir_;
  io::VideoFileSink video_, mask_;
  std::ofstream truth_;
};

}  // namespace doppel::eval
