// End-to-end: `doppel run --target` drawing the target actor into the real dance clip, and into an
// empty scene.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "render_run_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST_F(RenderRunCli, DrawsTheTargetInPlaceOfTheDancerSideBySide) {
  TempDir dir;
  const Shell r = sh("$DOPPEL run -q -i " + dance() + " --frames 24 --target " + quote(target().string()) +
                         " --layout side-by-side --set retarget.lookahead=5 -o " + quote((dir / "out").string() + "/") +
                         " --stats-json " + quote((dir / "s.json").string()),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "out")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 24);  // nothing lost to the lookaheads
  const cv::Mat last = cv::imread((dir / "out" / "000023.png").string());
  ASSERT_EQ(last.cols, 2 * 1920);
  ASSERT_EQ(last.rows, 1080);
  // Left: the source as it was; right: the result, which differs from it where the dancer was and
  // nearly nowhere else (the wall and floor far from him).
  const cv::Mat source = last(cv::Rect(0, 0, 1920, 1080)), result = last(cv::Rect(1920, 0, 1920, 1080));
  cv::Mat diff;
  cv::absdiff(source, result, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  const cv::Rect corner(0, 0, 300, 200);
  EXPECT_LT(cv::mean(diff(corner))[0], 1.0);
  EXPECT_GT(cv::countNonZero(diff > 40), 20000);  // a person-sized change
  const nlohmann::json s = [&] {
    std::ifstream in(dir / "s.json");
    return nlohmann::json::parse(in);
  }();
  EXPECT_THAT(s.dump(), HasSubstr("render"));
  // The run reports how well the target kept the constraints (the dancer's planted feet).
  ASSERT_TRUE(s.contains("retarget"));
  EXPECT_EQ(s["retarget"]["frames"], 24);
}

TEST_F(RenderRunCli, AnEmptySceneIsPassedThroughWithNoFrameLost) {
  TempDir dir;
  fs::create_directories(dir / "in");
  cv::Mat wall(360, 640, CV_8UC3);
  cv::randu(wall, 0, 255);
  cv::GaussianBlur(wall, wall, cv::Size(0, 0), 3);
  for (int i = 0; i < 12; ++i) cv::imwrite((dir / "in" / (std::to_string(100 + i) + ".png")).string(), wall);
  const Shell r = sh("$DOPPEL run -q -i " + quote((dir / "in").string()) + " --target " + quote(target().string()) +
                         " -o " + quote((dir / "out").string() + "/"),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "out")) frames += e.path().extension() == ".png";
  ASSERT_EQ(frames, 12);
  const cv::Mat out = cv::imread((dir / "out" / "000011.png").string());
  cv::Mat diff;
  cv::absdiff(out, wall, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1) > 0), 0);
}

}  // namespace
}  // namespace doppel::testing
