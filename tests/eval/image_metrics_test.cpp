// Image metrics against hand-computed values: identical, constant and striped images, shifts,
// masks and known offsets.
#include "eval/image_metrics.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doppel::eval {
namespace {

using ::testing::HasSubstr;

constexpr double C1 = (0.01 * 255) * (0.01 * 255);
constexpr double C2 = (0.03 * 255) * (0.03 * 255);

cv::Mat texture(int w, int h, int seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, {0, 0}, 1.2);
  return m;
}

TEST(ImageMetrics, IdenticalImagesScorePerfectly) {
  const cv::Mat a = texture(64, 48, 1);
  EXPECT_DOUBLE_EQ(ssim(a, a), 1.0);
  EXPECT_DOUBLE_EQ(ssim(a, a, {}, true), 1.0);
  EXPECT_EQ(mse(a, a), 0.0);
  EXPECT_EQ(psnr(a, a), std::numeric_limits<double>::infinity());
}

TEST(ImageMetrics, ConstantImagesFollowTheLuminanceTerm) {
  const cv::Mat a(20, 30, CV_8UC1, cv::Scalar(100)), b(20, 30, CV_8UC1, cv::Scalar(140));
  const double expected = (2 * 100.0 * 140 + C1) / (100.0 * 100 + 140.0 * 140 + C1);
  EXPECT_NEAR(ssim(a, b), expected, 1e-9);
  // In colour, each channel's constant is scored alone and the three averaged.
  const cv::Mat ca(20, 30, CV_8UC3, cv::Scalar(100, 50, 200)), cb(20, 30, CV_8UC3, cv::Scalar(140, 50, 180));
  const auto term = [](double x, double y) { return (2 * x * y + C1) / (x * x + y * y + C1); };
  EXPECT_NEAR(ssim(ca, cb, {}, true), (term(100, 140) + term(50, 50) + term(200, 180)) / 3, 1e-9);
  // On luminance: BT.601 of each.
  const double ya = 0.114 * 100 + 0.587 * 50 + 0.299 * 200, yb = 0.114 * 140 + 0.587 * 50 + 0.299 * 180;
  EXPECT_NEAR(ssim(ca, cb), term(ya, yb), 1e-9);
}

// Vertical stripes of period 2 stay periodic under the mirrored border, so every window holds the
// same two values with weights w_even (Gaussian taps at even offsets) and w_odd: mean
// w_e·p + w_o·q, variance w_e·w_o·(p − q)², covariance w_e·w_o·(p1 − q1)(p2 − q2).
TEST(ImageMetrics, StripesMatchTheFormulaWithTheGaussianWeights) {
  double w[2] = {0, 0}, total = 0;
  for (int k = -5; k <= 5; ++k) {
    const double g = std::exp(-k * k / (2 * 1.5 * 1.5));
    w[std::abs(k) % 2] += g;
    total += g;
  }
  const double we = w[0] / total, wo = w[1] / total;
  const double p1 = 40, q1 = 200, p2 = 60, q2 = 150;
  cv::Mat a(16, 24, CV_8UC1), b(16, 24, CV_8UC1);
  for (int c = 0; c < a.cols; ++c) {
    a.col(c).setTo(c % 2 ? q1 : p1);
    b.col(c).setTo(c % 2 ? q2 : p2);
  }
  const auto score = [&](double pa, double qa, double pb, double qb) {
    const double ma = we * pa + wo * qa, mb = we * pb + wo * qb;
    const double va = we * wo * (pa - qa) * (pa - qa), vb = we * wo * (pb - qb) * (pb - qb);
    const double cab = we * wo * (pa - qa) * (pb - qb);
    return (2 * ma * mb + C1) * (2 * cab + C2) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
  };
  // Even columns see p at the centre, odd ones q; half the columns are each.
  const double expected = (score(p1, q1, p2, q2) + score(q1, p1, q2, p2)) / 2;
  EXPECT_NEAR(ssim(a, b), expected, 1e-9);
  EXPECT_LT(expected, 0.99);  // the case is not trivially 1
}

// A 7×6 image small enough to sum every window directly: Gaussian weights from their formula,
// mirrored indices by hand, no OpenCV filtering.
TEST(ImageMetrics, ATinyImageMatchesTheFormulaSummedByHand) {
  constexpr int W = 7, H = 6;
  cv::Mat a(H, W, CV_8UC1), b(H, W, CV_8UC1);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      a.at<uint8_t>(r, c) = uint8_t((r * 37 + c * 91) % 256);
      b.at<uint8_t>(r, c) = uint8_t((r * 53 + c * 29 + 17) % 256);
    }
  double g[11], total = 0;
  for (int i = 0; i < 11; ++i) total += g[i] = std::exp(-(i - 5) * (i - 5) / (2 * 1.5 * 1.5));
  for (double& v : g) v /= total;
  // Mirror without repeating the edge (…2 1 0 1 2…), as often as the window needs.
  const auto mirror = [](int i, int n) {
    const int period = 2 * (n - 1);
    i = ((i % period) + period) % period;
    return i < n ? i : period - i;
  };
  double sum = 0;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
      for (int dr = 0; dr < 11; ++dr)
        for (int dc = 0; dc < 11; ++dc) {
          const double wgt = g[dr] * g[dc];
          const double x = a.at<uint8_t>(mirror(r + dr - 5, H), mirror(c + dc - 5, W));
          const double y = b.at<uint8_t>(mirror(r + dr - 5, H), mirror(c + dc - 5, W));
          ma += wgt * x, mb += wgt * y, saa += wgt * x * x, sbb += wgt * y * y, sab += wgt * x * y;
        }
      const double va = saa - ma * ma, vb = sbb - mb * mb, cab = sab - ma * mb;
      sum += (2 * ma * mb + C1) * (2 * cab + C2) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
    }
  const double expected = sum / (W * H);
  EXPECT_NEAR(ssim(a, b), expected, 1e-9);
  EXPECT_GT(expected, 0.01);
  EXPECT_LT(expected, 0.99);
  // The cached half gives the same figure.
  EXPECT_NEAR(ssim(ssim_stats(a), ssim_stats(b)), expected, 1e-9);
}

TEST(ImageMetrics, AShiftedTextureScoresClearlyBelowOne) {
  const cv::Mat a = texture(96, 72, 2);
  cv::Mat b;
  cv::warpAffine(a, b, cv::Matx23d(1, 0, 3, 0, 1, 0), a.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT_101);
  const double s = ssim(a, b);
  EXPECT_LT(s, 0.5);
  EXPECT_GT(psnr(a, a), psnr(a, b));
  // A one-pixel shift is more alike than a three-pixel one.
  cv::Mat b1;
  cv::warpAffine(a, b1, cv::Matx23d(1, 0, 1, 0, 1, 0), a.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT_101);
  EXPECT_GT(ssim(a, b1), s);
}

TEST(ImageMetrics, TheMaskRestrictsScoring) {
  const cv::Mat a = texture(80, 60, 3);
  cv::Mat mask = cv::Mat::zeros(a.size(), CV_8UC1);
  const cv::Rect scored(20, 15, 40, 30);
  mask(scored).setTo(255);
  // Noise farther from the scored area than the window's half-width (5 px) cannot reach it.
  cv::Mat noisy = a.clone();
  cv::Mat noise(a.size(), CV_8UC3);
  cv::randu(noise, 0, 60);
  cv::Mat far = cv::Mat::ones(a.size(), CV_8UC1) * 255;
  far(cv::Rect(scored.x - 6, scored.y - 6, scored.width + 12, scored.height + 12)).setTo(0);
  cv::add(noisy, noise, noisy, far);
  EXPECT_DOUBLE_EQ(ssim(a, noisy, mask), 1.0);
  EXPECT_DOUBLE_EQ(ssim(a, noisy, mask, true), 1.0);
  EXPECT_EQ(mse(a, noisy, mask), 0.0);
  EXPECT_LT(ssim(a, noisy), 0.95);
  EXPECT_GT(mse(a, noisy), 100.0);
  // Noise inside the scored area does count.
  cv::Mat inside = a.clone();
  cv::add(inside, noise, inside, mask);
  EXPECT_LT(ssim(a, inside, mask), 0.95);
}

TEST(ImageMetrics, AKnownOffsetGivesItsMseAndPsnr) {
  const cv::Mat a = texture(50, 40, 4) * 0.5;  // values ≤ 128: +10 never saturates
  const cv::Mat b = a + cv::Scalar::all(10);
  EXPECT_DOUBLE_EQ(mse(a, b), 100.0);
  EXPECT_NEAR(psnr(a, b), 28.1308, 1e-4);
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  EXPECT_DOUBLE_EQ(mse(ga, ga + 10), 100.0);
  // One channel off by 30: (30²)/3 over the three.
  cv::Mat c = a.clone();
  c += cv::Scalar(0, 30, 0);
  EXPECT_DOUBLE_EQ(mse(a, c), 300.0);
}

TEST(ImageMetrics, BadInputIsAUsageError) {
  const cv::Mat a = texture(32, 24, 5);
  EXPECT_THROW(ssim(a, texture(32, 25, 5)), UsageError);
  cv::Mat grey;
  cv::cvtColor(a, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(mse(a, grey), UsageError);
  cv::Mat f;
  a.convertTo(f, CV_32F);
  EXPECT_THROW(psnr(f, f), UsageError);
  EXPECT_THROW(ssim(a, a, cv::Mat::zeros(a.size(), CV_8UC1)), UsageError);
  EXPECT_THROW(ssim(a, a, cv::Mat::ones(a.size(), CV_32F)), UsageError);
  EXPECT_THROW(mse(a, a, cv::Mat::ones(10, 10, CV_8UC1)), UsageError);
  EXPECT_THROW(mse(cv::Mat(), cv::Mat()), UsageError);
  try {
    mse(a, a, cv::Mat::zeros(a.size(), CV_8UC1));
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("mask"));
  }
}

}  // namespace
}  // namespace doppel::eval
