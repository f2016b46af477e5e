// End-to-end: `doppel run` with the Fit stage on the real clips, its motion outputs and its
// debug view (WholeClip: the slow ones, which the sanitizer targets leave out).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "io/bvh.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string with_fit = " --set run.fit=true";

TEST(FitCli, DrawsTheFittedBodyOverTheFrames) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/dance_1080p30.mp4").string());
  auto plain = sh("$DOPPEL run -q -i " + clip + " --frames 5 --set run.detect=false -o " +
                      quote((dir / "plain" / "%03d.png").string()),
                  dir);
  ASSERT_EQ(plain.status, 0) << plain.err;
  auto drawn = sh("$DOPPEL run -q -i " + clip + " --frames 5" + with_fit + " --set run.overlay=fit -o " +
                      quote((dir / "fit" / "%03d.png").string()),
                  dir);
  ASSERT_EQ(drawn.status, 0) << drawn.err;
  for (int k = 0; k < 5; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%03d.png", k);
    const cv::Mat a = cv::imread((dir / "plain" / name).string()), b = cv::imread((dir / "fit" / name).string());
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a.size(), b.size());
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    // The dancer covers a few percent of the 1080p frame; the body drawn over her changes them.
    const double changed = cv::countNonZero(diff > 20) / double(diff.total());
    EXPECT_GT(changed, 0.005) << "frame " << k;
    EXPECT_LT(changed, 0.3) << "frame " << k;
  }
}

}  // namespace
}  // namespace doppel::testing
