// End-to-end: `doppel detect` on the real photo and clips, through the pipeline, writing JSONL,
// OpenPose JSON and annotated frames; and the tracker through every frame of every real clip
// (WholeClip: the slow ones, which the sanitizer targets leave out).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(DetectCli, HelpExplainsEveryFlag) {
  TempDir dir;
  auto h = sh("$DOPPEL detect --help", dir);
  EXPECT_EQ(h.status, 0);
  for (const char* flag : {"--input", "--jsonl", "--openpose-json", "--output", "--config", "--set",
                           "--frames", "BODY_25", "Exit codes"})
    EXPECT_THAT(h.out, HasSubstr(flag));
}

TEST(DetectCli, PhotoGivesOnePersonInOpenPoseJsonAndJsonl) {
  TempDir dir;
  const std::string photo = shared("data/real/messi5.jpg").string();
  const fs::path poses = dir / "poses", jsonl = dir / "poses.jsonl", annotated = dir / "annotated";
  auto r = sh("$DOPPEL detect --input " + quote(photo) + " --openpose-json " + quote(poses.string()) +
                  " --jsonl " + quote(jsonl.string()) + " --output " + quote(annotated.string() + "/"),
              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 in, 1 out"));

  std::ifstream in(poses / "messi5_keypoints.json");
  ASSERT_TRUE(in) << "no messi5_keypoints.json";
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["people"].size(), 1u);
  const auto& k = j["people"][0]["pose_keypoints_2d"];
  ASSERT_EQ(k.size(), 75u);
  const cv::Mat image = cv::imread(photo);
  // The nose inside the photo, above the neck and the mid-hip, and seen.
  const double nose_x = k[0], nose_y = k[1], nose_c = k[2], neck_y = k[4], mid_hip_y = k[25];
  EXPECT_GT(nose_x, 0);
  EXPECT_LT(nose_x, image.cols);
  EXPECT_GT(nose_y, 0);
  EXPECT_LT(nose_y, neck_y);
  EXPECT_LT(neck_y, mid_hip_y);
  EXPECT_GT(nose_c, 0.5);
  EXPECT_LE(nose_c, 1.0);

  const auto lines = read_json_lines(jsonl);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["frame"], 0);
  EXPECT_TRUE(lines[0]["present"].get<bool>());
  ASSERT_EQ(lines[0]["landmarks"].size(), 33u);
  ASSERT_EQ(lines[0]["landmarks"][0].size(), 5u);
  ASSERT_EQ(lines[0]["world"].size(), 33u);
  ASSERT_EQ(lines[0]["world"][0].size(), 3u);
  // The OpenPose nose is the BlazePose nose.
  EXPECT_NEAR(lines[0]["landmarks"][0][0].get<double>(), nose_x, 1e-3);

  // The annotated frame: the photo's size, and the overlay changed it.
  const cv::Mat drawn = cv::imread((annotated / "000000.png").string());
  ASSERT_EQ(drawn.size(), image.size());
  EXPECT_GT(cv::norm(drawn, image, cv::NORM_L1) / drawn.total(), 1.0);
}

TEST(DetectCli, First20FramesOfTheClipAreAllPresentInOrder) {
  TempDir dir;
  const std::string clip = shared("data/real/dance_1080p30.mp4").string();
  const fs::path jsonl = dir / "dance.jsonl", poses = dir / "poses";
  auto r = sh("$DOPPEL detect --input " + quote(clip) + " --frames 20 --jsonl " + quote(jsonl.string()) +
                  " --openpose-json " + quote(poses.string()),
              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::printf("%s", r.err.c_str());  // the latency and per-stage summary
  const auto lines = read_json_lines(jsonl);
  ASSERT_EQ(lines.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(lines[i]["frame"], i);
    EXPECT_NEAR(lines[i]["time"].get<double>(), i / 30.0, 1e-3);
    EXPECT_TRUE(lines[i]["present"].get<bool>());
  }
  EXPECT_TRUE(fs::exists(poses / "dance_1080p30_000000000000_keypoints.json"));
  EXPECT_TRUE(fs::exists(poses / "dance_1080p30_000000000019_keypoints.json"));
  EXPECT_FALSE(fs::exists(poses / "dance_1080p30_000000000020_keypoints.json"));
  // `doppel run --poses-out` writes the same lines while it runs the rest of the pipeline; it needs
  // Detect.
  const fs::path from_run = dir / "run.jsonl";
  r = sh("$DOPPEL run -q -i " + quote(clip) + " --frames 20 -o null --set run.fit=true --poses-out " +
             quote(from_run.string()),
         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json_lines(from_run), lines);
  r = sh("$DOPPEL run -q -i " + quote(clip) + " --frames 1 -o null --set run.detect=false --poses-out " +
             quote((dir / "none.jsonl").string()),
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(
      r.err,
      HasSubstr("--poses-out reads the person's landmarks (Detect's): it needs run.detect = true"));
}

TEST(DetectCli, ErrorsNameTheFile) {
  TempDir dir;
  auto missing = sh("$DOPPEL detect --input " + quote((dir / "nope.mp4").string()), dir);
  EXPECT_EQ(missing.status, 3);
  EXPECT_THAT(missing.err, HasSubstr("nope.mp4"));
  const std::string photo = quote(shared("data/real/messi5.jpg").string());
  auto unwritable = sh("$DOPPEL detect --input " + photo + " --jsonl " +
                           quote((dir / "no/such/dir/out.jsonl").string()),
                       dir);
  EXPECT_EQ(unwritable.status, 4);
  EXPECT_THAT(unwritable.err, HasSubstr("out.jsonl"));
}

}  // namespace
}  // namespace doppel::testing
