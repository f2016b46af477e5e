// The dancer upside down and lying on his side (the clip's frames turned by 180° and 90°), through
// the whole pipeline with a target: BlazePose's detector finds the person's rotation, so he is
// found on every frame with landmarks that turn with the image, and no frame fails.
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "render_run_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 12;
constexpr int kNose = 0, kLeftAnkle = 27, kRightAnkle = 28;  // BlazePose's landmark numbers

struct Turned {
  Shell run;
  nlohmann::json stats;
  std::vector<nlohmann::json> poses;
};

Turned run_turned(cv::RotateFlags rotation, const fs::path& target, const TempDir& dir) {
  const fs::path in = dir / "in";
  fs::create_directories(in);
  cv::VideoCapture dance(shared("data/real/dance_1080p30.mp4").string(), cv::CAP_FFMPEG);
  cv::Mat frame, small, turned;
  for (int i = 0; i < kFrames && dance.read(frame); ++i) {
    cv::resize(frame, small, {960, 540}, 0, 0, cv::INTER_AREA);
    cv::rotate(small, turned, rotation);
    cv::imwrite((in / (std::to_string(1000 + i) + ".png")).string(), turned);
  }
  Turned t;
  t.run = sh("$DOPPEL run -q -i " + quote(in.string()) + " --target " + quote(target.string()) + " -o null --poses-out " +
                 quote((dir / "poses.jsonl").string()) + " --stats-json " + quote((dir / "s.json").string()),
             dir);
  if (t.run.status == 0) {
    t.stats = read_json(dir / "s.json");
    t.poses = read_json_lines(dir / "poses.jsonl");
  }
  return t;
}

cv::Point2d landmark(const nlohmann::json& pose, int i) { return {pose["landmarks"][i][0], pose["landmarks"][i][1]}; }

// The clip turned by `rotation` runs to its end, the dancer is found on every frame and none
// fails; `where(nose, feet)` checks each frame's landmarks (feet: the ankles' midpoint).
void expect_found_on_every_frame(cv::RotateFlags rotation, const fs::path& target,
                                 const std::function<void(cv::Point2d nose, cv::Point2d feet)>& where) {
  TempDir dir;
  const Turned t = run_turned(rotation, target, dir);
  ASSERT_EQ(t.run.status, 0) << t.run.err;
  EXPECT_EQ(t.stats["frames_out"], kFrames);
  EXPECT_EQ(t.stats["frames_failed"], 0);
  ASSERT_EQ(t.poses.size(), static_cast<size_t>(kFrames));
  for (const auto& pose : t.poses) {
    ASSERT_TRUE(pose["present"].get<bool>()) << pose["frame"];
    SCOPED_TRACE("frame " + pose["frame"].dump());
    where(landmark(pose, kNose), (landmark(pose, kLeftAnkle) + landmark(pose, kRightAnkle)) / 2);
  }
}

TEST_F(RenderRunCli, AnUpsideDownDancerIsFoundOnEveryFrameAndNoFrameFails) {
  // Upside down: the nose is below the ankles in the image.
  expect_found_on_every_frame(cv::ROTATE_180, target(),
                              [](cv::Point2d nose, cv::Point2d feet) { EXPECT_GT(nose.y, feet.y + 100); });
}

TEST_F(RenderRunCli, ADancerLyingOnHisSideIsFoundOnEveryFrameAndNoFrameFails) {
  // Turned a quarter clockwise, the head is to the right of the feet and about level with them.
  expect_found_on_every_frame(cv::ROTATE_90_CLOCKWISE, target(), [](cv::Point2d nose, cv::Point2d feet) {
    EXPECT_GT(nose.x, feet.x + 100);
    EXPECT_GT(std::abs(nose.x - feet.x), 2 * std::abs(nose.y - feet.y));
  });
}

}  // namespace
}  // namespace doppel::testing
