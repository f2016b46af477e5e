// `doppel build-target` on two real photos (the demo's and messi5; the other five are in
// build_target_photos_test.cpp) and its bad input, and `doppel run --target` refusing a damaged or
// missing target.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "build_target_photo.h"
#include "cli.h"
#include "render_run_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

INSTANTIATE_TEST_SUITE_P(RealPhotos, BuildTargetPhoto,
                         ::testing::Values("apose/iper_001_11_1_0000.jpg", "messi5.jpg"), BuildTargetPhoto::name);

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


}  // namespace
}  // namespace doppel::testing
