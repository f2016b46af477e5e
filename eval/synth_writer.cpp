#include "eval/synth_writer.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/video_info.h"

namespace doppel::eval {
namespace fs = std::filesystem;

namespace {

nlohmann::json point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

void write_json_file(const fs::path& path, const nlohmann::json& json) {
  std::ofstream out(path);
  out << json.dump(1) << '\n';
  if (!out) throw OutputError(path.string() + ": cannot be written");
}

nlohmann::json camera_json(const Camera& camera, const Scene& scene, const std::vector<SceneObject>& objects) {
  nlohmann::json list = nlohmann::json::array();
  for (const SceneObject& o : objects) list.push_back(o.description);
  return {{"width", camera.width},
          {"height", camera.height},
          {"fx", camera.fx},
          {"fy", camera.fy},
          {"cx", camera.cx},
          {"cy", camera.cy},
          {"floor", {{"normal", {0, -1, 0}}, {"point", {0, scene.camera_height, 0}}}},
          {"wall", {{"normal", {0, 0, -1}}, {"point", {0, 0, scene.wall_z()}}}},
          {"objects", list}};
}

nlohmann::json truth_line(int64_t frame, double fps, const body::ShapedBody& body, const body::Pose& pose,
                          const std::array<Eigen::Vector3d, body::kJointCount>& camera_joints, const Camera& camera,
                          const PoseLandmarks& landmarks, const solver::FootContacts& contacts) {
  nlohmann::json rotations = nlohmann::json::array(), joints = nlohmann::json::array(),
                 pixels = nlohmann::json::array(), marks = nlohmann::json::array();
  for (int j = 0; j < body::kJointCount; ++j) {
    rotations.push_back({pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]});
    joints.push_back(point(camera_joints[j]));
    double uv[2];
    camera.project(camera_joints[j].data(), uv);
    pixels.push_back({uv[0], uv[1]});
  }
  for (const PoseLandmark& l : landmarks.landmarks) marks.push_back({l.x, l.y});
  const Eigen::Vector3d root = pose.tail<3>();
  return {{"frame", frame},
          {"time", static_cast<double>(frame) / fps},
          {"status", "fitted"},
          {"shape", std::vector<double>(body.beta.data(), body.beta.data() + body.beta.size())},
          {"shape_frozen", true},
          {"pose", {{"rotations", rotations}, {"translation", point(root)}}},
          {"joints", joints},
          {"joints_3d", joints},
          {"joints_2d", pixels},
          {"landmarks_2d", marks},
          {"contacts",
           {{"left_heel", contacts[solver::left_heel]},
            {"left_toe", contacts[solver::left_toe]},
            {"right_heel", contacts[solver::right_heel]},
            {"right_toe", contacts[solver::right_toe]}}}};
}

ClipWriter::ClipWriter(const fs::path& dir, const Camera& camera, double fps, const nlohmann::json& camera_file)
    : dir_(dir), video_((dir / "video.mkv").string(), "FFV1"), mask_((dir / "mask.mkv").string(), "FFV1") {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir.string() + ": cannot create the folder: " + ec.message());
  write_json_file(dir / "camera.json", camera_file);
  VideoInfo info;
  info.width = camera.width;
  info.height = camera.height;
  info.fps = {static_cast<int>(std::lround(fps * 1000)), 1000};
  video_.open(info);
  mask_.open(info);
  truth_.open(dir / "truth.jsonl");
  if (!truth_) throw OutputError((dir / "truth.jsonl").string() + ": cannot be written");
}

void ClipWriter::write(const cv::Mat3b& image, const cv::Mat1b& mask, const nlohmann::json& truth) {
  video_.write(image);
  cv::Mat3b mask3;
  cv::cvtColor(mask, mask3, cv::COLOR_GRAY2BGR);
  mask_.write(mask3);
  truth_ << truth.dump() << '\n';
}

void ClipWriter::close() {
  video_.close();
  mask_.close();
  truth_.close();
  if (!truth_) throw OutputError((dir_ / "truth.jsonl").string() + ": cannot be written");
}

}  // namespace doppel::eval
