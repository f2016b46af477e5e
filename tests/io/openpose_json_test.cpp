// OpenPose JSON: BlazePose's 33 landmarks land in the right BODY_25 slots, the file is what
// OpenPose writes, and the file names follow OpenPose's.
#include <fstream>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/openpose_json.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;

// Landmark i at (10 i, 1000 + i) with visibility i / 100: every slot says where it came from.
PoseLandmarks numbered() {
  PoseLandmarks p;
  p.present = true;
  for (int i = 0; i < pose_landmark_count; ++i)
    p.landmarks[i] = {10.0f * i, 1000.0f + i, 0, i / 100.0f, 1};
  return p;
}

// BODY_25 slot → BlazePose landmark, written out by hand from the two models' keypoint lists.
TEST(OpenPoseJson, MapsBlazePoseToBody25) {
  const Body25 b = body25_from_blazepose(numbered());
  const std::pair<int, int> direct[] = {
      {0, 0},   {2, 12},  {3, 14},  {4, 16},  {5, 11},  {6, 13},  {7, 15},  {9, 24},
      {10, 26}, {11, 28}, {12, 23}, {13, 25}, {14, 27}, {15, 5},  {16, 2},  {17, 8},
      {18, 7},  {19, 31}, {21, 29}, {22, 32}, {24, 30}};
  for (auto [k, i] : direct) {
    SCOPED_TRACE(k);
    EXPECT_FLOAT_EQ(b[3 * k], 10.0f * i);
    EXPECT_FLOAT_EQ(b[3 * k + 1], 1000.0f + i);
    EXPECT_FLOAT_EQ(b[3 * k + 2], i / 100.0f);
  }
  // Neck: between the shoulders (11, 12); mid-hip: between the hips (23, 24); the confidence
  // of the less visible end.
  EXPECT_FLOAT_EQ(b[3 * 1], 115);
  EXPECT_FLOAT_EQ(b[3 * 1 + 1], 1011.5f);
  EXPECT_FLOAT_EQ(b[3 * 1 + 2], 0.11f);
  EXPECT_FLOAT_EQ(b[3 * 8], 235);
  EXPECT_FLOAT_EQ(b[3 * 8 + 1], 1023.5f);
  EXPECT_FLOAT_EQ(b[3 * 8 + 2], 0.23f);
  // Small toes: BlazePose has none.
  for (int k : {20, 23})
    for (int c = 0; c < 3; ++c) EXPECT_EQ(b[3 * k + c], 0) << k;
}

TEST(OpenPoseJson, ConfidenceIsAProbabilityAndNaNIsNotFound) {
  PoseLandmarks p = numbered();
  p.landmarks[0].visibility = 1.5f;
  p.landmarks[12].x = std::numeric_limits<float>::quiet_NaN();
  const Body25 b = body25_from_blazepose(p);
  EXPECT_EQ(b[2], 1.0f);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(b[3 * 2 + c], 0);
}

TEST(OpenPoseJson, WritesWhatOpenPoseWrites) {
  const Body25 b = body25_from_blazepose(numbered());
  const auto j = nlohmann::json::parse(openpose_json({b}));
  EXPECT_DOUBLE_EQ(j["version"].get<double>(), 1.3);
  ASSERT_EQ(j["people"].size(), 1u);
  const auto& k = j["people"][0]["pose_keypoints_2d"];
  ASSERT_EQ(k.size(), 75u);
  for (size_t i = 0; i < 75; ++i) EXPECT_FLOAT_EQ(k[i].get<float>(), b[i]) << i;
  EXPECT_TRUE(j["people"][0]["hand_left_keypoints_2d"].empty());
  EXPECT_EQ(nlohmann::json::parse(openpose_json({}))["people"].size(), 0u);
}

TEST(OpenPoseJson, NamesFilesLikeOpenPose) {
  EXPECT_EQ(openpose_image_file_name("messi5"), "messi5_keypoints.json");
  EXPECT_EQ(openpose_video_file_name("dance", 0), "dance_000000000000_keypoints.json");
  EXPECT_EQ(openpose_video_file_name("dance", 1234), "dance_000000001234_keypoints.json");
  EXPECT_EQ(openpose_video_file_name("", 7), "000000000007_keypoints.json");
}

TEST(OpenPoseJson, WritesTheFileAndNamesItWhenItCannot) {
  testing::TempDir dir;
  const auto file = dir / "a_keypoints.json";
  write_openpose_json(file, {});
  std::ifstream in(file);
  EXPECT_EQ(nlohmann::json::parse(in)["people"].size(), 0u);
  try {
    write_openpose_json(dir / "missing/a_keypoints.json", {});
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing/a_keypoints.json")) << e.what();
  }
}

}  // namespace
}  // namespace doppel::io
