#include "core/camera.h"

#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "testing.h"

namespace doppel {
namespace {

using ::testing::HasSubstr;

using doppel::testing::TempDir;

TEST(Camera, FieldOfViewGivesTheFocalLength) {
  const Camera c = Camera::from_fov(1920, 1080, 90);
  EXPECT_NEAR(c.fx, 960, 1e-9);  // tan 45° = 1
  EXPECT_EQ(c.fy, c.fx);
  EXPECT_EQ(c.cx, 960);
  EXPECT_EQ(c.cy, 540);
  EXPECT_NEAR(c.horizontal_fov_degrees(), 90, 1e-9);
  EXPECT_THROW(Camera::from_fov(1920, 1080, 0), UsageError);
  EXPECT_THROW(Camera::from_focal(1920, 1080, -5), UsageError);
}

TEST(Camera, ProjectsThroughThePrincipalPoint) {
  const Camera c = Camera::from_focal(640, 480, 500);
  const double p[3] = {0.2, -0.1, 2.0};
  double uv[2];
  c.project(p, uv);
  EXPECT_NEAR(uv[0], 320 + 500 * 0.1, 1e-12);
  EXPECT_NEAR(uv[1], 240 - 500 * 0.05, 1e-12);
}

void write_calibration(const std::filesystem::path& file, double k1) {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  fs << "image_width" << 1280 << "image_height" << 720;
  fs << "camera_matrix" << cv::Mat(cv::Matx33d(1000, 0, 639.5, 0, 1000, 359.5, 0, 0, 1));
  fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 5, 1>(k1, 0, 0, 0, 0));
}

TEST(Camera, LoadsOpenCvCalibrationAndScalesIt) {
  TempDir dir;
  write_calibration(dir.path() / "cam.yaml", 0);
  const Camera same = Camera::load(dir.path() / "cam.yaml", 1280, 720);
  EXPECT_EQ(same.fx, 1000);
  EXPECT_EQ(same.cx, 640);  // OpenCV's 639.5 is a pixel centre; doppel's corner is at 0
  EXPECT_EQ(same.cy, 360);
  EXPECT_FALSE(same.distorted());
  const Camera half = Camera::load(dir.path() / "cam.yaml", 640, 360);
  EXPECT_EQ(half.fx, 500);
  EXPECT_EQ(half.cx, 320);
  EXPECT_THROW(Camera::load(dir.path() / "cam.yaml", 640, 480), InputError);  // another aspect ratio
  EXPECT_THROW(Camera::load(dir.path() / "missing.yaml", 640, 480), InputError);
  std::ofstream(dir.path() / "empty.yaml") << "%YAML:1.0\nfoo: 1\n";
  try {
    Camera::load(dir.path() / "empty.yaml", 1280, 720);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera_matrix")) << e.what();
  }
}

TEST(Camera, UndistortsRadialDistortion) {
  TempDir dir;
  const double k1 = -0.2;
  write_calibration(dir.path() / "cam.yaml", k1);
  const Camera c = Camera::load(dir.path() / "cam.yaml", 1280, 720);
  ASSERT_TRUE(c.distorted());
  // An ideal point, distorted by OpenCV's model x' = x(1 + k1 r²) in normalised coordinates.
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  const cv::Point2d ideal(c.fx * x + c.cx, c.fy * y + c.cy);
  const cv::Point2d seen(c.fx * x * (1 + k1 * r2) + c.cx, c.fy * y * (1 + k1 * r2) + c.cy);
  const auto back = c.undistort({seen});
  EXPECT_NEAR(back[0].x, ideal.x, 0.05);
  EXPECT_NEAR(back[0].y, ideal.y, 0.05);
}

}  // namespace
}  // namespace doppel
