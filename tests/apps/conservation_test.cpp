// End-to-end: the doppel binary on real clips and on broken inputs.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

TEST(Conservation, VtestAviKeepsAll795FramesThroughAPipe) {
  TempDir dir;
  auto stats = dir / "stats.json";
  auto r = sh("$DOPPEL run -i " + vtest() + " -o - --stats-json " + quote(stats.string()) +
              stream_only + " | $DOPPEL probe -i - --count --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  auto probe = nlohmann::json::parse(r.out);
  EXPECT_EQ(probe["frames_counted"], 795);
  EXPECT_EQ(probe["width"], 768);
  EXPECT_EQ(probe["height"], 576);
  EXPECT_DOUBLE_EQ(probe["fps"].get<double>(), 10.0);
  auto s = read_json(stats);
  EXPECT_EQ(s["frames_in"], 795);
  EXPECT_EQ(s["frames_out"], 795);
  EXPECT_EQ(s["dropped"], 0);
  EXPECT_EQ(s["end_reason"], "end_of_input");
  EXPECT_THAT(r.err, HasSubstr("795 in, 795 out, 0 dropped"));
}

TEST(Conservation, Street720p50KeepsEveryFrameIntoAVideoFile) {
  if (!have("ffprobe")) GTEST_SKIP() << "ffprobe not installed (scripts/bootstrap.sh installs it)";
  TempDir dir;
  std::string clip = shared("data/real/street_hug_720p50.avi").string();
  int64_t truth = ffprobe_frames(clip, dir);
  ASSERT_GT(truth, 150);
  auto out = (dir / "out.mp4").string();
  auto stats = dir / "stats.json";
  auto r = sh("$DOPPEL run -i " + quote(clip) + " -o " + quote(out) + " --stats-json " +
                  quote(stats.string()) + stream_only,
              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json(stats)["frames_out"], truth);
  EXPECT_EQ(ffprobe_frames(out, dir), truth);
  auto probe = sh("$DOPPEL probe -i " + quote(out) + " --json", dir);
  ASSERT_EQ(probe.status, 0) << probe.err;
  auto j = nlohmann::json::parse(probe.out);
  EXPECT_EQ(j["width"], 1280);
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 50.0);
}

}  // namespace
}  // namespace doppel::testing
