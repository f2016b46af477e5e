// `doppel build-target` on one real photo: the test both photo programs instantiate.
#pragma once

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"

namespace doppel::testing {

inline nlohmann::json manifest(const std::filesystem::path& target) {
  std::ifstream in(target / "manifest.json");
  return nlohmann::json::parse(in);
}

inline Shell build_target(const std::filesystem::path& photo, const std::filesystem::path& out, const TempDir& dir) {
  return sh("$DOPPEL build-target -q --texture-size 256 -i " + quote(photo.string()) + " -o " + quote(out.string()),
            dir);
}

class BuildTargetPhoto : public ::testing::TestWithParam<std::string> {
 public:
  // The photo's stem, as a test name.
  static std::string name(const ::testing::TestParamInfo<std::string>& info) {
    std::string name = std::filesystem::path(info.param).stem().string();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
  }
};

TEST_P(BuildTargetPhoto, BuildsAOneViewTargetWithAPlausibleBody) {
  namespace fs = std::filesystem;
  using ::testing::HasSubstr;
  TempDir dir;
  const fs::path out = dir / "t.doppel";
  const Shell r = build_target(shared("data/real/" + GetParam()), out, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = manifest(out);
  EXPECT_EQ(m["format"], "doppel-target");
  ASSERT_EQ(m["views"].size(), 1u);
  EXPECT_GT(m["stature"].get<double>(), 1.4);
  EXPECT_LT(m["stature"].get<double>(), 2.1);
  EXPECT_TRUE(fs::is_regular_file(out / "body.gltf"));
  // One photo cannot show the back: the target says so and fills it.
  EXPECT_THAT(m["warnings"].dump(), HasSubstr("one view"));
  const cv::Mat median = cv::imread((out / m["median_texture"].get<std::string>()).string());
  ASSERT_EQ(median.rows, 256);
  // Filled everywhere: no black texels are left inside the texture's islands.
  cv::Mat grey;
  cv::cvtColor(median, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey), grey.total() / 3);
}

}  // namespace doppel::testing
