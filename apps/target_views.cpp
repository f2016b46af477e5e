#include "apps/target_views.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "io/image_sequence.h"

namespace doppel::apps {

namespace {

namespace fs = std::filesystem;

constexpr int kLeftShoulder = 11, kRightShoulder = 12, kLeftHip = 23, kRightHip = 24;

double frame_score(const PoseLandmarks& l) {
  int seen = 0;
  for (const PoseLandmark& p : l.landmarks) seen += p.visibility > 0.5f;
  return l.presence * seen / static_cast<double>(pose_landmark_count);
}

// One input as a list of readers of its frames: an image, a folder of images, or a video.
class FrameReader {
 public:
  explicit FrameReader(const std::string& input) : input_(input) {
    if (fs::is_directory(input)) {
      for (const auto& e : fs::directory_iterator(input))
        if (e.is_regular_file() && io::has_image_extension(e.path().string())) files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end(), io::natural_less);
      if (files_.empty()) throw InputError(input + ": the folder holds no image");
    } else if (!fs::exists(input)) {
      throw InputError(input + ": no such file or folder");
    } else if (io::has_image_extension(input)) {
      files_.push_back(input);
    } else if (!video_.open(input) || !video_.isOpened()) {
      throw InputError(input + ": neither an image nor a video OpenCV can read");
    }
  }
  bool still_images() const { return !files_.empty(); }
  // The next frame and its name; false at the end.
  bool next(cv::Mat& image, std::string& name) {
    if (still_images()) {
      if (next_ >= files_.size()) return false;
      name = files_[next_++];
      image = cv::imread(name, cv::IMREAD_COLOR);
      if (image.empty()) throw InputError(name + ": cannot be read as an image");
      return true;
    }
    if (!video_.read(image) || image.empty()) return false;
    name = fmt::format("{}#{}", input_, frame_++);
    return true;
  }

 private:
  std::string input_;
  std::vector<std::string> files_;
  size_t next_ = 0;
  cv::VideoCapture video_;
  int frame_ = 0;
};

}  // namespace

double landmark_yaw_degrees(const PoseLandmarks& l) {
  if (!l.present) return std::nan("");
  const auto& w = l.world;
  const cv::Point3f left = (w[kLeftShoulder] - w[kRightShoulder]) + (w[kLeftHip] - w[kRightHip]);
  // Facing the camera, the body's left is on the image's right (+x); turning it about its
  // vertical axis swings that direction into depth (z away from the camera).
  if (std::hypot(left.x, left.z) < 1e-3) return std::nan("");
  return std::atan2(left.z, left.x) * 180 / std::numbers::pi;
}

std::vector<TargetFrame> choose_target_frames(const std::vector<std::string>& inputs, int views,
                                              detect::PoseTracker& tracker, int& skipped,
                                              const std::function<void(const std::string&)>& progress) {
  if (views < 1) throw UsageError(fmt::format("--views {}: at least one view is needed", views));
  std::vector<TargetFrame> best(views);
  skipped = 0;
  int read = 0;
  for (const std::string& input : inputs) {
    FrameReader reader(input);
    tracker.reset();
    cv::Mat image;
    std::string name;
    while (reader.next(image, name)) {
      // Photos are unrelated to each other: look for the person afresh in each.
      if (reader.still_images()) tracker.reset();
      TargetFrame frame;
      frame.landmarks = tracker.process(image);
      ++read;
      const double yaw = landmark_yaw_degrees(frame.landmarks);
      if (!frame.landmarks.present || !std::isfinite(yaw)) {
        ++skipped;
        if (progress) progress(fmt::format("{}: no person found, skipped", name));
        continue;
      }
      frame.source = name;
      frame.yaw_degrees = yaw;
      frame.score = frame_score(frame.landmarks);
      const double sector = 360.0 / views;
      const int k = static_cast<int>(std::floor(std::fmod(yaw + sector / 2 + 720, 360.0) / sector)) % views;
      if (best[k].image.empty() || frame.score > best[k].score) {
        frame.image = image.clone();
        best[k] = std::move(frame);
      }
      if (progress && (reader.still_images() || read % 30 == 0))
        progress(fmt::format("read {} frame(s); {}: yaw {:.0f}°", read, name, yaw));
    }
  }
  std::vector<TargetFrame> out;
  for (TargetFrame& f : best)
    if (!f.image.empty()) out.push_back(std::move(f));
  return out;
}

}  // namespace doppel::apps
