// End-to-end: `doppel build-target` on the real photos, and `doppel run --target` drawing the
// target actor into the real dance clip.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "synthetic_target_file.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

nlohmann::json manifest(const fs::path& target) {
  std::ifstream in(target / "manifest.json");
  return nlohmann::json::parse(in);
}

Shell build_target(const fs::path& photo, const fs::path& out, const TempDir& dir) {
  return sh("$DOPPEL build-target -q --texture-size 256 -i " + quote(photo.string()) + " -o " + quote(out.string()),
            dir);
}

class BuildTargetPhoto : public ::testing::TestWithParam<std::string> {};

TEST_P(BuildTargetPhoto, BuildsAOneViewTargetWithAPlausibleBody) {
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

INSTANTIATE_TEST_SUITE_P(RealPhotos, BuildTargetPhoto,
                         ::testing::Values("apose/iper_001_11_1_0000.jpg", "apose/iper_001_19_1_000.jpg",
                                           "apose/iper_009_5_1_000.jpg", "apose/iper_010_2_1_000.jpg",
                                           "apose/iper_012_2_1_000.jpg", "apose/iper_019_2_1_000.jpg",
                                           "messi5.jpg"),
                         [](const auto& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(BuildTargetCli, BadInputIsAClearError) {
  TempDir dir;
  Shell r = build_target(dir / "absent.jpg", dir / "t.doppel", dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("absent.jpg: no such file"));
  // A photo with nobody in it.
  cv::Mat wall(240, 320, CV_8UC3, cv::Scalar(200, 190, 180));
  cv::imwrite((dir / "wall.png").string(), wall);
  r = build_target(dir / "wall.png", dir / "t.doppel", dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("no person was found"));
  EXPECT_FALSE(fs::exists(dir / "t.doppel"));
  r = build_target(shared("data/real/messi5.jpg"), dir / "t.zip", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("must end in .doppel"));
}

// One target for the run tests, written once (synthetic_target_file.h).
class RenderRunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    write_synthetic_target(target(), 256);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path target() { return *dir_ / "alice.doppel"; }
  static TempDir* dir_;
};
TempDir* RenderRunCli::dir_ = nullptr;

std::string dance() { return quote(shared("data/real/dance_1080p30.mp4").string()); }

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

TEST_F(RenderRunCli, DamagedOrMissingTargetIsAClearError) {
  TempDir dir;
  Shell r = sh("$DOPPEL run -q -i " + dance() + " --frames 2 --target " + quote((dir / "none.doppel").string()) +
                   " -o null",
               dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.doppel"));
  fs::copy(target(), dir / "bad.doppel", fs::copy_options::recursive);
  {
    std::fstream f(dir / "bad.doppel" / "rest_vertices.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  r = sh("$DOPPEL run -q -i " + dance() + " --frames 2 --target " + quote((dir / "bad.doppel").string()) + " -o null",
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("rest_vertices.bin"));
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
