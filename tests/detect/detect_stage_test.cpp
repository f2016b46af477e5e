// The Detect stage as the pipeline runs it: the packet gets the pose, a frame without a person
// is counted apart (no_person, not a failure), a person whose landmarks are refused is a failure
// (pose_failed), and smoothing follows the configuration.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/config.h"
#include "detect/detect_stage.h"
#include "testing.h"

namespace doppel::detect {
namespace {

FramePacket packet_of(const cv::Mat& image, int64_t index = 0, double pts = 0) {
  FramePacket p;
  p.index = index;
  p.pts = pts;
  p.image = image;
  return p;
}

cv::Mat messi() {
  cv::Mat m = cv::imread(testing::shared("data/real/messi5.jpg").string());
  EXPECT_FALSE(m.empty());
  return m;
}

TEST(DetectStage, FillsThePacketWithThePersonInAPhoto) {
  DetectStage stage(detect_stage_options(Config::defaults()));
  EXPECT_EQ(stage.name(), "detect");
  const cv::Mat bgr = messi();
  FramePacket p = packet_of(bgr);
  stage.process(p);
  EXPECT_EQ(p.status, PacketStatus::ok);
  ASSERT_TRUE(p.pose.has_value());
  EXPECT_TRUE(p.pose->present);
  EXPECT_GT(p.pose->presence, 0.9f);
  ASSERT_EQ(p.pose->mask.size(), p.pose->mask_area.size());
  EXPECT_EQ(p.pose->mask.type(), CV_8UC1);
  EXPECT_GT(cv::countNonZero(p.pose->mask > 128), p.pose->mask_area.area() / 10);
  // The nose above the hips, inside the image.
  const PoseLandmark& nose = p.pose->landmarks[0];
  EXPECT_GT(nose.x, 0);
  EXPECT_LT(nose.x, bgr.cols);
  EXPECT_LT(nose.y, (p.pose->landmarks[23].y + p.pose->landmarks[24].y) / 2);
  // The image is left as it was: drawing is another stage's business.
  EXPECT_EQ(cv::norm(p.image, bgr, cv::NORM_INF), 0);
}

TEST(DetectStage, APersonFoundWhoseLandmarksAreRefusedIsAPoseFailure) {
  Config config = Config::defaults();
  config.set("detect.min_presence=1");  // no landmark model is ever that sure
  DetectStage stage(detect_stage_options(config));
  FramePacket p = packet_of(messi());
  stage.process(p);
  EXPECT_EQ(p.status, PacketStatus::pose_failed);
  EXPECT_THAT(p.status_message,
              ::testing::HasSubstr("a person was found but not their landmarks (presence 0."));
  EXPECT_THAT(p.status_message, ::testing::HasSubstr("< detect.min_presence 1)"));
  ASSERT_TRUE(p.pose.has_value());
  EXPECT_FALSE(p.pose->present);
}

TEST(DetectStage, ABlankFrameIsNotPresentAndCountedApartFromTheFailures) {
  DetectStage stage(detect_stage_options(Config::defaults()));
  cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  FramePacket p = packet_of(blank);
  stage.process(p);
  EXPECT_EQ(p.status, PacketStatus::no_person);
  EXPECT_EQ(p.status_message, "detect: no person in view");
  ASSERT_TRUE(p.pose.has_value());
  EXPECT_FALSE(p.pose->present);
  EXPECT_TRUE(p.pose->mask.empty());
}

TEST(DetectStage, SmoothingIsConfigured) {
  Config config = Config::defaults();
  DetectStageOptions on = detect_stage_options(config);
  ASSERT_TRUE(on.smoothing.has_value());
  EXPECT_DOUBLE_EQ(on.smoothing->min_cutoff, 0.05);
  EXPECT_DOUBLE_EQ(on.smoothing->beta, 80.0);
  EXPECT_DOUBLE_EQ(on.smoothing->derivative_cutoff, 1.0);
  config.set("detect.smoothing=false");
  EXPECT_FALSE(detect_stage_options(config).smoothing.has_value());
}

// A person who jumps 40 px from one frame to the next: raw landmarks follow at once, smoothed
// ones lag behind (the One-Euro filter at 30 fps), and both start from the same first frame.
TEST(DetectStage, SmoothedLandmarksLagASuddenJump) {
  Config config = Config::defaults();
  DetectStage smoothed(detect_stage_options(config));
  config.set("detect.smoothing=false");
  DetectStage raw(detect_stage_options(config));
  const cv::Mat first = messi();
  cv::Mat moved;
  cv::warpAffine(first, moved, cv::Matx23d(1, 0, 40, 0, 1, 0), first.size());
  FramePacket r0 = packet_of(first), s0 = packet_of(first);
  raw.process(r0);
  smoothed.process(s0);
  ASSERT_TRUE(r0.pose->present && s0.pose->present);
  EXPECT_FLOAT_EQ(s0.pose->landmarks[0].x, r0.pose->landmarks[0].x);
  FramePacket r1 = packet_of(moved, 1, 1 / 30.0), s1 = packet_of(moved, 1, 1 / 30.0);
  raw.process(r1);
  smoothed.process(s1);
  ASSERT_TRUE(r1.pose->present && s1.pose->present);
  const float raw_shift = r1.pose->landmarks[0].x - r0.pose->landmarks[0].x;
  const float smoothed_shift = s1.pose->landmarks[0].x - s0.pose->landmarks[0].x;
  EXPECT_NEAR(raw_shift, 40, 8);
  EXPECT_LT(smoothed_shift, raw_shift - 1);
  EXPECT_GE(smoothed_shift, 0);
}

}  // namespace
}  // namespace doppel::detect
