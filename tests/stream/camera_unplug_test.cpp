// The pipeline on a camera unplugged mid-stream (the fake V4L2 device: ENODEV on dequeue): the run
// ends with the device's error, whose exit code is 5, and the y4m written up to then is valid,
// holding exactly the frames counted out.
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../io/fake_v4l2_device.h"
#include "io/byte_stream.h"
#include "io/v4l2_source.h"
#include "io/y4m_sink.h"
#include "io/y4m_source.h"
#include "stream/pipeline.h"
#include "testing.h"

namespace doppel::stream {
namespace {

using ::testing::HasSubstr;

TEST(CameraUnplug, EndsTheRunWithTheDevicesErrorAndAValidOutput) {
  testing::TempDir dir;
  const std::string out = (dir / "out.y4m").string();
  auto device = std::make_shared<testing::FakeV4l2Device>();
  device->unplug_after = 12;
  io::V4l2SourceSettings settings;
  settings.width = 320;
  settings.height = 240;
  PipelineOptions options;
  options.queue_capacity = 2;
  options.drop_when_full = true;  // a camera: drop at the source rather than hold the driver back
  RunResult r;
  int64_t in = 0, kept = 0, dropped = 0;
  {
    Pipeline p(std::make_unique<io::V4l2Source>("/dev/video0", settings, device), {},
               std::make_unique<io::Y4mSink>(io::FdWriter::open(out), "420jpeg"), options);
    r = p.run();
    in = p.stats().frames_in();
    kept = p.stats().frames_out();
    dropped = p.stats().dropped();
  }
  EXPECT_EQ(r.reason, EndReason::error);
  ASSERT_TRUE(r.error);
  EXPECT_EQ(static_cast<int>(r.error->code()), 5);
  EXPECT_THAT(r.error->what(), HasSubstr("/dev/video0: device unplugged at frame 12"));
  EXPECT_EQ(in, 12);
  EXPECT_EQ(in, kept + dropped);
  EXPECT_GE(kept, 1);
  EXPECT_TRUE(device->leak_free());

  io::Y4mSource back(io::FdReader::open(out));
  cv::Mat frame;
  io::FrameMeta meta;
  int64_t frames = 0;
  while (back.read(frame, meta)) {
    EXPECT_EQ(frame.size(), cv::Size(320, 240));
    ++frames;
  }
  EXPECT_EQ(frames, kept);
}

}  // namespace
}  // namespace doppel::stream
