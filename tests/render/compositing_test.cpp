// Alpha-over and the side-by-side view, against values computed by hand.
#include "render/compositing.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace doppel::render {
namespace {

cv::Mat noise(int w, int h, int type, int seed) {
  cv::Mat m(h, w, type);
  cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

cv::Mat with_alpha(const cv::Mat& bgr, int alpha) {
  cv::Mat a(bgr.size(), CV_8UC1, cv::Scalar(alpha)), out;
  cv::merge(std::vector<cv::Mat>{bgr, a}, out);
  return out;
}

TEST(Compositing, OpaqueAndTransparentLayersAreExact) {
  const cv::Mat colour = noise(33, 17, CV_8UC3, 1), background = noise(33, 17, CV_8UC3, 2);
  cv::Mat out;
  composite(with_alpha(colour, 0), background, out);
  EXPECT_EQ(cv::norm(out, background, cv::NORM_INF), 0);
  composite(with_alpha(colour, 255), background, out);
  EXPECT_EQ(cv::norm(out, colour, cv::NORM_INF), 0);
}

TEST(Compositing, HalfCoverageBlendsRoundedToNearest) {
  const cv::Mat colour = noise(40, 20, CV_8UC3, 3), background = noise(40, 20, CV_8UC3, 4);
  cv::Mat out = background.clone();
  composite(with_alpha(colour, 128), out, out);  // in place over the background
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        const double l = colour.at<cv::Vec3b>(y, x)[c], b = background.at<cv::Vec3b>(y, x)[c];
        ASSERT_EQ(out.at<cv::Vec3b>(y, x)[c], std::lround((128 * l + 127 * b) / 255)) << x << "," << y;
      }
}

TEST(Compositing, MismatchedLayersAreInternalErrors) {
  cv::Mat out;
  EXPECT_THROW(composite(noise(8, 8, CV_8UC3, 1), noise(8, 8, CV_8UC3, 2), out), std::logic_error);
  EXPECT_THROW(composite(noise(8, 8, CV_8UC4, 1), noise(9, 8, CV_8UC3, 2), out), std::logic_error);
  EXPECT_THROW(side_by_side(noise(8, 8, CV_8UC3, 1), noise(8, 8, CV_8UC1, 2)), std::logic_error);
}

TEST(Compositing, SideBySidePutsTheSourceLeftAndTheResultRight) {
  const cv::Mat left = noise(30, 20, CV_8UC3, 5), right = noise(25, 20, CV_8UC3, 6);
  const cv::Mat both = side_by_side(left, right);
  ASSERT_EQ(both.size(), cv::Size(55, 20));
  EXPECT_EQ(cv::norm(both.colRange(0, 30), left, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(both.colRange(30, 55), right, cv::NORM_INF), 0);
  // A right image twice as tall is halved, aspect kept.
  const cv::Mat tall(40, 50, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat scaled = side_by_side(left, tall);
  ASSERT_EQ(scaled.size(), cv::Size(30 + 25, 20));
  EXPECT_EQ(cv::norm(scaled.colRange(30, 55), cv::Mat(20, 25, CV_8UC3, cv::Scalar(10, 20, 30)), cv::NORM_INF), 0);
}

}  // namespace
}  // namespace doppel::render
