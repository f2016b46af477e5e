// V4l2Source on the fake device: format negotiation, buffers, decoding, drops, timing, failures.
#include "tests/io/v4l2_testing.h"

namespace {

using namespace v4l2_testing;

// ---- negotiation ----

TEST(V4l2Source, AutoPicksMjpegWhenOffered) {
  auto dev = camera({V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG});
  V4l2Source source("/dev/video0", settings(), dev);
  EXPECT_EQ(source.info().pixel_format, "MJPG");
  EXPECT_EQ(dev->format.fmt.pix.pixelformat, V4L2_PIX_FMT_MJPEG);
}

TEST(V4l2Source, AutoFallsBackToYuyv) {
  auto dev = camera({V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_YUYV});
  V4l2Source source("/dev/video0", settings(), dev);
  EXPECT_EQ(source.info().pixel_format, "YUYV");
  EXPECT_EQ(dev->format.fmt.pix.pixelformat, V4L2_PIX_FMT_YUYV);
}

TEST(V4l2Source, AutoPicksYuyvWhereOnlyItHasTheRequestedSize) {
  auto dev = camera({V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV});
  dev->sizes = {{640, 480}, {320, 240}};
  dev->format_sizes[V4L2_PIX_FMT_MJPEG] = {{640, 480}};
  {
    V4l2Source source("/dev/video0", settings(), dev);
    EXPECT_EQ(source.info().pixel_format, "YUYV");
    EXPECT_EQ(source.info().width, 320);
  }

  dev->format_sizes[V4L2_PIX_FMT_MJPEG] = {{1280, 720}, {640, 480}};
  auto s = settings();
  s.width = 1920;
  s.height = 1080;  // neither has it: MJPEG, at the nearest size
  V4l2Source snapped("/dev/video0", s, dev);
  EXPECT_EQ(snapped.info().pixel_format, "MJPG");
  EXPECT_EQ(snapped.info().width, 1280);
}

TEST(V4l2Source, HonoursExplicitFormat) {
  auto dev = camera();
  V4l2Source yuyv("/dev/video0", settings(Format::yuyv), dev);
  EXPECT_EQ(yuyv.info().pixel_format, "YUYV");

  auto only_yuyv = camera({V4L2_PIX_FMT_YUYV});
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(Format::mjpeg), only_yuyv); }),
            "/dev/video0 does not offer MJPG (it offers: YUYV)");
  EXPECT_TRUE(only_yuyv->leak_free());
}

TEST(V4l2Source, NoUsableFormatListsWhatTheDeviceOffers) {
  auto dev = camera({V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_H264});
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(), dev); }),
            "/dev/video0 offers neither MJPG nor YUYV (it offers: NV12, H264)");
  EXPECT_TRUE(dev->leak_free());
}

TEST(V4l2Source, ReportsTheSizeAndRateTheDriverChose) {
  auto dev = camera();
  dev->sizes = {{640, 480}, {160, 120}};
  dev->rates = {30, 15};
  auto s = settings(Format::yuyv);
  s.width = 1280;
  s.height = 720;
  s.fps = 60;
  V4l2Source source("/dev/video0", s, dev);
  EXPECT_EQ(dev->format.fmt.pix.width, 640u);  // what was asked is snapped by the driver
  EXPECT_EQ(source.info().width, 640);
  EXPECT_EQ(source.info().height, 480);
  EXPECT_EQ(source.info().fps.num, 30);
  EXPECT_EQ(source.info().fps.den, 1);
  Frame f;
  ASSERT_TRUE(source.read(f.bgr, f.meta));
  EXPECT_EQ(f.bgr.size(), cv::Size(640, 480));
}

TEST(V4l2Source, KeepsTheRequestedRateWhenTheDriverCannotSetIt) {
  auto dev = camera();
  dev->rates.clear();
  auto s = settings();
  s.fps = 29.97;
  V4l2Source source("/dev/video0", s, dev);
  EXPECT_DOUBLE_EQ(source.info().fps.value(), 29.97);
}

TEST(V4l2Source, DescribesItself) {
  auto dev = camera();
  dev->card = "HD Webcam C920";
  V4l2Source source("/dev/video0", settings(), dev);
  const VideoInfo& info = source.info();
  EXPECT_TRUE(info.live);
  EXPECT_EQ(info.frame_count, -1);
  EXPECT_EQ(info.description, "V4L2 /dev/video0 (HD Webcam C920)");
}

TEST(V4l2Source, SettingsComeFromTheConfig) {
  Config config = Config::defaults();
  auto s = V4l2SourceSettings::from_config(config);
  EXPECT_EQ(s.width, 1280);
  EXPECT_EQ(s.height, 720);
  EXPECT_DOUBLE_EQ(s.fps, 30.0);
  EXPECT_EQ(s.format, Format::automatic);
  EXPECT_EQ(s.buffers, 4);

  config.set("input.v4l2.format=mjpeg");
  EXPECT_EQ(V4l2SourceSettings::from_config(config).format, Format::mjpeg);
  config.set("input.v4l2.format=h264");
  const std::string message = usage_error([&] { V4l2SourceSettings::from_config(config); });
  EXPECT_THAT(message, HasSubstr("input.v4l2.format"));
  EXPECT_THAT(message, HasSubstr("h264"));
}

// ---- buffers ----

TEST(V4l2Source, WorksWithFewerBuffersThanAskedAndFailsWithNone) {
  auto few = camera();
  few->max_buffers = 2;
  {
    V4l2Source source("/dev/video0", settings(), few);
    EXPECT_EQ(few->requested_buffers, 4u);
    EXPECT_EQ(few->mmaps, 2);
    read_frames(source, 5);  // each buffer goes round more than once
  }
  EXPECT_TRUE(few->leak_free());

  auto none = camera();
  none->max_buffers = 0;
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(), none); }),
            "/dev/video0: the driver granted no capture buffers");
  EXPECT_TRUE(none->leak_free());
}

// ---- decoding ----

TEST(V4l2Source, YuyvFramesMatchThePattern) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  dev->yuyv_padding = 64;  // lines longer than the pixels: the decoder must honour bytesperline
  V4l2Source source("/dev/video0", settings(), dev);
  auto frames = read_frames(source, 3);
  for (int i = 0; i < 3; ++i) {
    const auto& f = frames[static_cast<size_t>(i)];
    ASSERT_EQ(f.bgr.type(), CV_8UC3);
    Diff d = diff(f.bgr, test_pattern(320, 240, i));
    EXPECT_LE(d.max, kYuyvMax) << "frame " << i;
    EXPECT_LE(d.mean, kYuyvMean) << "frame " << i;
  }
  // The pattern moves: frame 1 is not frame 0.
  EXPECT_GT(diff(frames[1].bgr, test_pattern(320, 240, 0)).max, 3 * kYuyvMax);
}

TEST(V4l2Source, MjpegFramesMatchThePattern) {
  auto dev = camera({V4L2_PIX_FMT_MJPEG});
  V4l2Source source("/dev/video0", settings(), dev);
  auto frames = read_frames(source, 3);
  for (int i = 0; i < 3; ++i) {
    Diff d = diff(frames[static_cast<size_t>(i)].bgr, test_pattern(320, 240, i));
    EXPECT_LE(d.max, kJpegMax) << "frame " << i;
    EXPECT_LE(d.mean, kJpegMean) << "frame " << i;
  }
}

TEST(V4l2Source, DeliveredFramesDoNotShareMemory) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  V4l2Source source("/dev/video0", settings(), dev);
  cv::Mat frame;
  FrameMeta meta;
  ASSERT_TRUE(source.read(frame, meta));
  cv::Mat kept = frame;  // a downstream stage still holds frame 0
  ASSERT_TRUE(source.read(frame, meta));
  EXPECT_LE(diff(kept, test_pattern(320, 240, 0)).max, kYuyvMax);
}

// ---- drops ----

TEST(V4l2Source, CountsSequenceGapsExactly) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  dev->skipped = {3, 4, 7};
  V4l2Source source("/dev/video0", settings(), dev);
  auto frames = read_frames(source, 6);  // sequences 0 1 2 5 6 8
  const std::vector<int64_t> want = {0, 0, 0, 2, 0, 1};
  const std::vector<int> sequence = {0, 1, 2, 5, 6, 8};
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].meta.dropped_by_device, want[i]) << "frame " << i;
    EXPECT_EQ(frames[i].meta.dropped_corrupt, 0) << "frame " << i;
    EXPECT_LE(diff(frames[i].bgr, test_pattern(320, 240, sequence[i])).max, kYuyvMax)
        << "frame " << i;
  }
}

TEST(V4l2Source, ACameraSendingOnlyCorruptFramesTimesOut) {
  auto dev = camera({V4L2_PIX_FMT_MJPEG});
  for (uint32_t s = 2; s < 100000; ++s) dev->corrupt.insert(s);
  auto s = settings();
  s.frame_timeout = std::chrono::milliseconds(200);
  V4l2Source source("/dev/video0", s, dev);
  read_frames(source, 2);
  cv::Mat frame;
  FrameMeta meta;
  EXPECT_THAT(device_error([&] { source.read(frame, meta); }),
              ::testing::MatchesRegex("/dev/video0: no frame it could decode for 0.2 s at frame 2 \\([0-9]+ corrupt\\)"));
}

TEST(V4l2Source, SkipsAndCountsCorruptFrames) {
  auto dev = camera({V4L2_PIX_FMT_MJPEG});
  dev->corrupt = {2};
  dev->error_flagged = {5, 6};
  dev->skipped = {8};
  V4l2Source source("/dev/video0", settings(), dev);
  auto frames = read_frames(source, 6);  // sequences 0 1 3 4 7 9
  const std::vector<int64_t> corrupt = {0, 0, 1, 0, 2, 0};
  const std::vector<int64_t> by_device = {0, 0, 0, 0, 0, 1};
  const std::vector<int> sequence = {0, 1, 3, 4, 7, 9};
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].meta.dropped_corrupt, corrupt[i]) << "frame " << i;
    EXPECT_EQ(frames[i].meta.dropped_by_device, by_device[i]) << "frame " << i;
    EXPECT_LE(diff(frames[i].bgr, test_pattern(320, 240, sequence[i])).mean, kJpegMean)
        << "frame " << i;
  }
}

// ---- timing ----

TEST(V4l2Source, UsesDriverTimestamps) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  dev->skipped = {2};
  V4l2Source source("/dev/video0", settings(), dev);
  auto frames = read_frames(source, 3);  // sequences 0 1 3, 40 ms apart, from t = 1000 s
  const std::vector<int> sequence = {0, 1, 3};
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].meta.capture_ns, 1'000'000'000'000 + sequence[i] * 40'000'000LL);
    EXPECT_NEAR(frames[i].meta.pts, sequence[i] * 0.04, 1e-9);
  }
}

TEST(V4l2Source, StampsFramesItselfWithoutMonotonicTimestamps) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  dev->monotonic_timestamps = false;
  V4l2Source source("/dev/video0", settings(), dev);
  int64_t before = doppel::now_ns();
  auto frames = read_frames(source, 3);
  int64_t after = doppel::now_ns();
  EXPECT_EQ(frames[0].meta.pts, 0.0);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].meta.capture_ns, before);
    EXPECT_LE(frames[i].meta.capture_ns, after);
    if (i > 0) {
      EXPECT_GE(frames[i].meta.pts, frames[i - 1].meta.pts);
    }
  }
}

TEST(V4l2Source, RetriesInterruptedCalls) {
  auto dev = camera({V4L2_PIX_FMT_YUYV});
  dev->interrupt_every = 2;
  {
    V4l2Source source("/dev/video0", settings(), dev);
    auto frames = read_frames(source, 4);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(diff(frames[static_cast<size_t>(i)].bgr, test_pattern(320, 240, i)).max, kYuyvMax);
    }
  }
  EXPECT_TRUE(dev->leak_free());
}

// ---- failures ----

void expect_unplug_after(int k, bool shows_in_poll) {
  auto dev = camera();
  dev->unplug_after = k;
  dev->unplug_shows_in_poll = shows_in_poll;
  {
    V4l2Source source("/dev/video0", settings(), dev);
    read_frames(source, k);
    cv::Mat frame;
    FrameMeta meta;
    EXPECT_EQ(device_error([&] { source.read(frame, meta); }),
              "/dev/video0: device unplugged at frame " + std::to_string(k));
  }
  EXPECT_TRUE(dev->leak_free());
}

TEST(V4l2Source, UnpluggedWhileDequeuing) {
  expect_unplug_after(5, false);
}
TEST(V4l2Source, UnpluggedAsSeenByPoll) {
  expect_unplug_after(3, true);
}

TEST(V4l2Source, StalledDeviceTimesOut) {
  auto dev = camera();
  dev->stall_after = 2;
  V4l2Source source("/dev/video0", settings(), dev);
  read_frames(source, 2);
  cv::Mat frame;
  FrameMeta meta;
  EXPECT_EQ(device_error([&] { source.read(frame, meta); }),
            "/dev/video0: no frame for 3 s at frame 2");
}

TEST(V4l2Source, MissingDevice) {
  auto dev = camera();
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video7", settings(), dev); }),
            "/dev/video7: no such device");
  EXPECT_EQ(dev->opens, 0);
}

TEST(V4l2Source, PermissionDenied) {
  auto dev = camera();
  dev->open_errno = EACCES;
  std::string message = device_error([&] { V4l2Source("/dev/video0", settings(), dev); });
  EXPECT_THAT(message, HasSubstr("/dev/video0"));
  EXPECT_THAT(message, HasSubstr("permission denied"));
}

TEST(V4l2Source, BusyDevice) {
  for (unsigned long request : {VIDIOC_S_FMT, VIDIOC_REQBUFS, VIDIOC_STREAMON}) {
    auto dev = camera();
    dev->busy_request = request;
    EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(), dev); }),
              "/dev/video0: device busy (another program is using it)");
    EXPECT_TRUE(dev->leak_free()) << "after EBUSY on request " << request;
  }
}

TEST(V4l2Source, NotACaptureDevice) {
  auto output = camera();
  output->capabilities = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(), output); }),
            "/dev/video0 (Fake Camera) is not a capture device");
  EXPECT_TRUE(output->leak_free());

  auto no_streaming = camera();
  no_streaming->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
  EXPECT_EQ(device_error([&] { V4l2Source("/dev/video0", settings(), no_streaming); }),
            "/dev/video0 (Fake Camera) does not support streaming");
  EXPECT_TRUE(no_streaming->leak_free());
}

TEST(V4l2Source, ReleasesEverythingItTook) {
  auto dev = camera();
  {
    V4l2Source source("/dev/video0", settings(), dev);
    read_frames(source, 10);
    EXPECT_EQ(dev->open_fds.size(), 1u);
    EXPECT_EQ(dev->mapped.size(), 4u);
  }
  EXPECT_EQ(dev->opens, 1);
  EXPECT_EQ(dev->streamons, 1);
  EXPECT_EQ(dev->streamoffs, 1);
  EXPECT_EQ(dev->munmaps, 4);
  EXPECT_TRUE(dev->leak_free());
}

}  // namespace
