// The dancer leaves the view for 3 s (90 frames at 30 fps) and comes back: Fit and Retarget let him go once the hold
// (fit.hold_seconds) is over, so no stale pose of the target is drawn over the empty scene, and
// they take him up again when he returns.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "render_run_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kBefore = 30, kGap = 90, kAfter = 30;  // frames: dancing, empty, dancing again

TEST_F(RenderRunCli, APersonLeavingForThreeSecondsIsLetGoAndTakenUpAgain) {
  TempDir dir;
  fs::create_directories(dir / "in");
  cv::VideoCapture dance(shared("data/real/dance_1080p30.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(dance.isOpened());
  std::vector<cv::Mat> inputs;
  cv::Mat frame, small;
  for (int i = 0; i < kBefore + kAfter && dance.read(frame); ++i) {
    cv::resize(frame, small, {960, 540}, 0, 0, cv::INTER_AREA);
    inputs.push_back(small.clone());
  }
  ASSERT_EQ(inputs.size(), static_cast<size_t>(kBefore + kAfter));
  cv::Mat empty(540, 960, CV_8UC3);
  cv::randu(empty, 0, 255);
  cv::GaussianBlur(empty, empty, cv::Size(0, 0), 3);
  inputs.insert(inputs.begin() + kBefore, kGap, empty);
  for (size_t i = 0; i < inputs.size(); ++i)
    cv::imwrite((dir / "in" / (std::to_string(1000 + i) + ".png")).string(), inputs[i]);

  const fs::path stats = dir / "stats.json";
  const Shell r = sh("$DOPPEL run -q -i " + quote((dir / "in").string()) + " --target " +
                         quote(target().string()) + " -o " + quote((dir / "out").string() + "/") +
                         " --stats-json " + quote(stats.string()),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  // Each empty frame is counted as one with no person in view, apart from the failures: none.
  const nlohmann::json counts = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(counts["frames_by_status"]["no_person"], kGap) << counts["frames_by_status"];
  EXPECT_EQ(counts["frames_failed"], 0) << counts["frames_by_status"];
  const auto changed = [&](size_t i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    const cv::Mat out = cv::imread((dir / "out" / name).string());
    EXPECT_FALSE(out.empty()) << name;
    if (out.empty()) return -1;
    cv::Mat diff;
    cv::absdiff(out, inputs[i], diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(diff > 40);
  };
  // The target is drawn where the dancer is, before he leaves and after he is back.
  EXPECT_GT(changed(kBefore - 1), 5000);
  EXPECT_GT(changed(kBefore + kGap + kAfter - 1), 5000);
  // The last pose stands in for the 0.5 s hold (15 frames); after it the empty scene comes out
  // exactly as it went in: no target, no actor replaced.
  int last_drawn = -1;
  for (int i = kBefore; i < kBefore + kGap; ++i)
    if (changed(i) != 0) last_drawn = i;
  std::printf("last frame of the gap with the target drawn: %d (the gap starts at %d)\n", last_drawn, kBefore);
  EXPECT_GE(last_drawn, kBefore + 10);
  EXPECT_LT(last_drawn, kBefore + 20);
}

}  // namespace
}  // namespace doppel::testing
