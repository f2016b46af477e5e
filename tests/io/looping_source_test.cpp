// A looped input plays its frames again and again with rising timestamps, ends only when it has no
// frame at all, and refuses a restart that changes the frame size.
#include "io/looping_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace doppel::io {
namespace {

// `frames` frames of `width` × 8 whose first pixel holds the frame's number.
class CountingSource : public Source {
 public:
  CountingSource(int frames, int width) : frames_(frames) {
    info_.width = width;
    info_.height = 8;
    info_.fps = {25, 1};
    info_.frame_count = frames;
    info_.description = "counting";
  }
  const VideoInfo& info() const override { return info_; }
  bool read(cv::Mat& bgr, FrameMeta& meta) override {
    if (next_ == frames_) return false;
    bgr = cv::Mat(info_.height, info_.width, CV_8UC3, cv::Scalar::all(0));
    bgr.at<cv::Vec3b>(0, 0)[0] = static_cast<uchar>(next_);
    meta.pts = next_++ / 25.0;
    return true;
  }

 private:
  int frames_, next_ = 0;
  VideoInfo info_;
};

TEST(LoopingSource, StartsAgainAtTheEndWithRisingTimestamps) {
  int opens = 0;
  LoopingSource source(
      [&] {
        ++opens;
        return std::make_unique<CountingSource>(3, 16);
      },
      Rational{10, 1});
  EXPECT_EQ(source.info().fps.value(), 10.0);
  EXPECT_EQ(source.info().frame_count, -1);
  EXPECT_THAT(source.info().description, ::testing::HasSubstr("counting"));
  std::vector<int> numbers;
  std::vector<double> pts;
  cv::Mat frame;
  FrameMeta meta;
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE(source.read(frame, meta));
    numbers.push_back(frame.at<cv::Vec3b>(0, 0)[0]);
    pts.push_back(meta.pts);
  }
  EXPECT_THAT(numbers, ::testing::ElementsAre(0, 1, 2, 0, 1, 2, 0));
  EXPECT_THAT(pts, ::testing::ElementsAre(0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6));
  EXPECT_EQ(source.restarts(), 2);
  EXPECT_EQ(opens, 3);
}

TEST(LoopingSource, AnInputWithoutFramesEnds) {
  int opens = 0;
  LoopingSource source(
      [&] {
        ++opens;
        return std::make_unique<CountingSource>(0, 16);
      },
      Rational{10, 1});
  cv::Mat frame;
  FrameMeta meta;
  EXPECT_FALSE(source.read(frame, meta));
  EXPECT_EQ(opens, 1);
}

TEST(LoopingSource, ARestartOfAnotherSizeIsAnInputError) {
  int opens = 0;
  LoopingSource source([&] { return std::make_unique<CountingSource>(2, ++opens == 1 ? 16 : 20); }, Rational{10, 1});
  cv::Mat frame;
  FrameMeta meta;
  ASSERT_TRUE(source.read(frame, meta));
  ASSERT_TRUE(source.read(frame, meta));
  try {
    source.read(frame, meta);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("counting: reopened at 20x8, was 16x8"));
  }
}

}  // namespace
}  // namespace doppel::io
