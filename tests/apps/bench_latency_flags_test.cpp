// End-to-end: `doppel bench-latency` plays a small clip as a live camera through the whole
// pipeline, once per lookahead, and reports each run; bad flags fail before any run starts.
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli.h"
#include "synthetic_target_file.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// Written once: a synthetic target (no views) and six frames of the dance clip at 320×180, which a
// run at 10 fps for one second plays one and a half times (the input loops).
class BenchLatencyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    write_synthetic_target(target(), 128);
    fs::create_directories(frames());
    cv::VideoCapture clip(shared("data/real/dance_1080p30.mp4").string());
    cv::Mat frame, small;
    for (int i = 0; i < 6 && clip.read(frame); ++i) {
      cv::resize(frame, small, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
      cv::imwrite((frames() / fmt::format("{:03d}.png", i)).string(), small);
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path target() { return *dir_ / "alice.doppel"; }
  static fs::path frames() { return *dir_ / "frames"; }
  static std::string bench(const std::string& flags) {
    return "$DOPPEL bench-latency -i " + quote(frames().string()) + " --target " + quote(target().string()) + " " +
           flags;
  }
  static TempDir* dir_;
};
TempDir* BenchLatencyCli::dir_ = nullptr;

TEST_F(BenchLatencyCli, BadFlagsFailBeforeAnyRun) {
  TempDir dir;
  Shell r = sh(bench("--fps 0"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--fps"));
  r = sh(bench("--seconds -1"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--seconds"));
  // A window of 2 s at 10 fps holds 20 frames: the second lookahead cannot fit, and the first
  // does not run either.
  r = sh(bench("--fps 10 --seconds 1 --lookahead 0 25"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("lookahead (25 frames)"));
  EXPECT_THAT(r.err, Not(HasSubstr("offered")));
  r = sh("$DOPPEL bench-latency -q -i " + quote(frames().string()) + " --target " +
             quote((dir / "none.doppel").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.doppel"));
}

}  // namespace
}  // namespace doppel::testing
