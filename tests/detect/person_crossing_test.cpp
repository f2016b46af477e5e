// Two people crossing: the dancer of the dance clip (A, dancing in place) and a second dancer (B,
// the same clip mirrored, a second later and dressed in other colours — its red and blue swapped —,
// cut out by its own mask) walking across the frame in front of A. The tracker was following A when B came; once B has passed it must follow A again,
// not B, and while they are apart it must never be on B.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "detect/model_files.h"
#include "detect/pose_tracker.h"
#include "testing.h"

namespace doppel::detect {
namespace {

constexpr int kLeftHip = 23, kRightHip = 24;
constexpr int kFrames = 90;
constexpr int kAloneFrames = 10;  // A alone first: the tracker has found A when B comes
constexpr double kApart = 120;  // px at 640 wide: farther apart than this, the two do not overlap

PoseTrackerOptions options(PersonPolicy person) {
  PoseTrackerOptions o;
  o.backend = onnxruntime_available() ? Backend::onnxruntime : Backend::opencv;
  o.models = models_dir(cache_dir());
  o.person = person;
  return o;
}

double hips_x(const PoseResult& r) { return 0.5 * (r.landmarks[kLeftHip].x + r.landmarks[kRightHip].x); }

TEST(PersonCrossing, TheTrackedPersonStaysFollowedWhenAnotherWalksAcrossInFront) {
  cv::VideoCapture clip(testing::shared("data/real/dance_1080p30.mp4").string());
  ASSERT_TRUE(clip.isOpened());
  std::vector<cv::Mat> frames;
  for (cv::Mat frame, small; static_cast<int>(frames.size()) < kFrames + 40 && clip.read(frame);) {
    cv::resize(frame, small, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
    frames.push_back(small.clone());
  }
  ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames + 40));

  // A alone, and B (mirrored, 40 frames later) alone with its mask: where each really is.
  PoseTracker alone_a(options(PersonPolicy::largest)), alone_b(options(PersonPolicy::largest));
  std::vector<double> a_x(kFrames), b_x(kFrames);
  std::vector<cv::Mat> b_image(kFrames), b_mask(kFrames);
  for (int t = 0; t < kFrames; ++t) {
    const PoseResult a = alone_a.process(frames[t]);
    ASSERT_TRUE(a.present) << "frame " << t;
    a_x[t] = hips_x(a);
    cv::flip(frames[t + 40], b_image[t], 1);
    cv::cvtColor(b_image[t], b_image[t], cv::COLOR_BGR2RGB);
    const PoseResult b = alone_b.process(b_image[t]);
    ASSERT_TRUE(b.present) << "frame " << t;
    b_mask[t] = b.full_mask(b_image[t].size()) >= 128;
    // B walks from 260 px left of A to 260 px right of it.
    const double walked = std::max(0.0, static_cast<double>(t - kAloneFrames) / (kFrames - 1 - kAloneFrames));
    const double shift = -260 + 520.0 * walked + a_x[t] - hips_x(b);
    const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
    cv::warpAffine(b_image[t], b_image[t], move, b_image[t].size());
    cv::warpAffine(b_mask[t], b_mask[t], move, b_mask[t].size(), cv::INTER_NEAREST);
    b_x[t] = hips_x(b) + shift;
  }

  PoseTracker tracker(options(PersonPolicy::tracked));
  int apart = 0, on_a = 0, after = 0, after_on_a = 0;
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat both = frames[t].clone();
    if (t >= kAloneFrames) b_image[t].copyTo(both, b_mask[t]);  // B in front
    const PoseResult r = tracker.process(both);
    if (t < kAloneFrames) continue;
    const double gap = std::abs(a_x[t] - b_x[t]);
    if (gap <= kApart) continue;  // overlapping: either may be what the model sees
    ++apart;
    const bool followed_a = r.present && std::abs(hips_x(r) - a_x[t]) < std::abs(hips_x(r) - b_x[t]);
    on_a += followed_a;
    EXPECT_FALSE(r.present && !followed_a)
        << "frame " << t << ": tracking B at x " << hips_x(r) << " (A at " << a_x[t] << ", B at " << b_x[t] << ")";
    if (b_x[t] > a_x[t]) {  // B has passed
      ++after;
      after_on_a += followed_a;
    }
  }
  std::printf("crossing: A followed in %d of %d frames where the two are apart, %d of %d after B passed\n", on_a,
              apart, after_on_a, after);
  ASSERT_GT(after, 20);
  EXPECT_GE(after_on_a, after * 9 / 10);
}

}  // namespace
}  // namespace doppel::detect
