// V4l2Sink on the fake loopback output: formats, sizes, retries, removal, and a camera played into it.
#include "tests/io/v4l2_testing.h"

namespace {

using namespace v4l2_testing;

TEST(V4l2Sink, WritesYuyvThatDecodesToTheInput) {
  auto dev = loopback();
  V4l2Sink sink("/dev/video1", "yuyv", dev);
  sink.open(output_info());
  const auto& pix = dev->format.fmt.pix;
  EXPECT_EQ(dev->format.type, V4L2_BUF_TYPE_VIDEO_OUTPUT);
  EXPECT_EQ(pix.width, 320u);
  EXPECT_EQ(pix.height, 240u);
  EXPECT_EQ(pix.pixelformat, V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(pix.bytesperline, 320u * 2);
  EXPECT_EQ(pix.sizeimage, 320u * 240 * 2);
  EXPECT_EQ(dev->parm.type, V4L2_BUF_TYPE_VIDEO_OUTPUT);
  EXPECT_EQ(dev->parm.parm.output.timeperframe.numerator, 1u);
  EXPECT_EQ(dev->parm.parm.output.timeperframe.denominator, 30u);

  for (int i = 0; i < 3; ++i) sink.write(test_pattern(320, 240, i));
  sink.close();
  ASSERT_EQ(dev->written.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    auto& bytes = dev->written[static_cast<size_t>(i)];
    ASSERT_EQ(bytes.size(), 320u * 240 * 2);
    cv::Mat decoded;
    cv::cvtColor(cv::Mat(240, 320, CV_8UC2, bytes.data()), decoded, cv::COLOR_YUV2BGR_YUYV);
    Diff d = diff(decoded, test_pattern(320, 240, i));
    EXPECT_LE(d.max, kYuyvMax) << "frame " << i;
    EXPECT_LE(d.mean, kYuyvMean) << "frame " << i;
  }
  EXPECT_TRUE(dev->leak_free());
}

TEST(V4l2Sink, YuyvAgreesWithAnIndependentEncoder) {
  auto dev = loopback();
  V4l2Sink sink("/dev/video1", "yuyv", dev);
  sink.open(output_info());
  cv::Mat pattern = test_pattern(320, 240, 7);
  sink.write(pattern);
  std::vector<uint8_t> reference(320 * 240 * 2);
  doppel::testing::encode_yuyv(pattern, reference.data(), 320 * 2);
  ASSERT_EQ(dev->written.at(0).size(), reference.size());
  int worst = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    worst = std::max(worst, std::abs(int{dev->written[0][i]} - int{reference[i]}));
  }
  EXPECT_LE(worst, 1);  // integer vs floating-point rounding
}

TEST(V4l2Sink, WritesI420AndBgr24) {
  cv::Mat pattern = test_pattern(320, 240, 0);

  auto i420 = loopback();
  V4l2Sink yuv("/dev/video1", "yuv420", i420);
  yuv.open(output_info());
  EXPECT_EQ(i420->format.fmt.pix.pixelformat, V4L2_PIX_FMT_YUV420);
  EXPECT_EQ(i420->format.fmt.pix.sizeimage, 320u * 240 * 3 / 2);
  yuv.write(pattern);
  ASSERT_EQ(i420->written.size(), 1u);
  ASSERT_EQ(i420->written[0].size(), 320u * 240 * 3 / 2);
  cv::Mat decoded;
  cv::cvtColor(cv::Mat(360, 320, CV_8UC1, i420->written[0].data()), decoded,
               cv::COLOR_YUV2BGR_I420);
  Diff d = diff(decoded, pattern);
  EXPECT_LE(d.max, kI420Max);
  EXPECT_LE(d.mean, kI420Mean);

  auto bgr = loopback();
  V4l2Sink packed("/dev/video1", "bgr24", bgr);
  packed.open(output_info());
  EXPECT_EQ(bgr->format.fmt.pix.pixelformat, V4L2_PIX_FMT_BGR24);
  cv::Mat roi = test_pattern(400, 240, 0)(cv::Rect(40, 0, 320, 240));  // rows not contiguous
  packed.write(roi);
  ASSERT_EQ(bgr->written.size(), 1u);
  cv::Mat expected = roi.clone();
  EXPECT_EQ(bgr->written[0], std::vector<uint8_t>(expected.datastart, expected.dataend));
}

TEST(V4l2Sink, RejectsAnUnknownFormatNamingTheKey) {
  const std::string message = usage_error([] { V4l2Sink("/dev/video1", "rgb565", loopback()); });
  EXPECT_THAT(message, HasSubstr("output.v4l2_format"));
  EXPECT_THAT(message, HasSubstr("rgb565"));
}

TEST(V4l2Sink, NeedsAnOutputDevice) {
  auto dev = camera();
  V4l2Sink sink("/dev/video0", "yuyv", dev);
  EXPECT_EQ(device_error([&] { sink.open(output_info()); }),
            "/dev/video0 is not a video output device (is v4l2loopback loaded?)");
  EXPECT_TRUE(dev->leak_free());

  V4l2Sink missing("/dev/video9", "yuyv", dev);
  EXPECT_THAT(device_error([&] { missing.open(output_info()); }),
              HasSubstr("/dev/video9: no such device"));
}

TEST(V4l2Sink, RejectsSizesThePixelFormatCannotHold) {
  V4l2Sink yuyv("/dev/video1", "yuyv", loopback());
  EXPECT_THROW(yuyv.open(output_info(321, 240)), OutputError);
  V4l2Sink i420("/dev/video1", "yuv420", loopback());
  EXPECT_THROW(i420.open(output_info(320, 241)), OutputError);

  auto dev = loopback();
  V4l2Sink sink("/dev/video1", "yuyv", dev);
  sink.open(output_info());
  EXPECT_THROW(sink.write(test_pattern(160, 120, 0)), OutputError);
  EXPECT_TRUE(dev->written.empty());
}

TEST(V4l2Sink, RetriesWhileTheDeviceIsNotReady) {
  auto dev = loopback();
  dev->write_eagain = 3;
  dev->interrupt_every = 2;
  V4l2Sink sink("/dev/video1", "yuyv", dev);
  sink.open(output_info());
  sink.write(test_pattern(320, 240, 0));
  ASSERT_EQ(dev->written.size(), 1u);
  EXPECT_EQ(dev->written[0].size(), 320u * 240 * 2);
}

TEST(V4l2Sink, ReportsRemovalAndWriteErrors) {
  auto removed = loopback();
  removed->remove_after_writes = 2;
  {
    V4l2Sink sink("/dev/video1", "yuyv", removed);
    sink.open(output_info());
    sink.write(test_pattern(320, 240, 0));
    sink.write(test_pattern(320, 240, 1));
    EXPECT_EQ(device_error([&] { sink.write(test_pattern(320, 240, 2)); }),
              "/dev/video1: device removed");
  }
  EXPECT_TRUE(removed->leak_free());

  auto failing = loopback();
  failing->write_errno = EINVAL;
  V4l2Sink sink("/dev/video1", "yuyv", failing);
  sink.open(output_info());
  try {
    sink.write(test_pattern(320, 240, 0));
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/video1: write failed"));
  }

  auto stuck = loopback();
  stuck->write_eagain = 1'000'000;
  V4l2Sink stuck_sink("/dev/video1", "yuyv", stuck);
  stuck_sink.open(output_info());
  EXPECT_THROW(stuck_sink.write(test_pattern(320, 240, 0)), OutputError);
}

TEST(V4l2Sink, CloseIsIdempotent) {
  auto dev = loopback();
  V4l2Sink sink("/dev/video1", "yuyv", dev);
  sink.open(output_info());
  sink.close();
  sink.close();
  EXPECT_EQ(dev->closes, 1);
  EXPECT_TRUE(dev->leak_free());
}

// A camera's frames played straight into a loopback output arrive unchanged in layout.
TEST(V4l2Sink, CarriesCapturedFramesThrough) {
  auto cam = camera({V4L2_PIX_FMT_YUYV});
  V4l2Source source("/dev/video0", settings(), cam);
  auto out = loopback();
  V4l2Sink sink("/dev/video1", "yuyv", out);
  sink.open(source.info());
  for (auto& f : read_frames(source, 2)) sink.write(f.bgr);
  ASSERT_EQ(out->written.size(), 2u);
  EXPECT_EQ(out->format.fmt.pix.width, 320u);
  EXPECT_EQ(out->parm.parm.output.timeperframe.denominator, 30u);
}

}  // namespace
