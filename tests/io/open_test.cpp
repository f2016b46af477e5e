#include "io/open.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "io/video_file_source.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;

TEST(SinkKind, ChosenFromTheArgument) {
  testing::TempDir dir;
  EXPECT_EQ(sink_kind("-"), SinkKind::y4m);
  EXPECT_EQ(sink_kind("y4m:/tmp/x"), SinkKind::y4m);
  EXPECT_EQ(sink_kind("clip.Y4M"), SinkKind::y4m);
  EXPECT_EQ(sink_kind("raw:-"), SinkKind::raw);
  EXPECT_EQ(sink_kind("null"), SinkKind::null);
  EXPECT_EQ(sink_kind("/dev/video3"), SinkKind::v4l2);
  EXPECT_EQ(sink_kind("frames/%05d.png"), SinkKind::png_sequence);
  EXPECT_EQ(sink_kind("frames/"), SinkKind::png_sequence);
  EXPECT_EQ(sink_kind(dir.path().string()), SinkKind::png_sequence);
  EXPECT_EQ(sink_kind("out.mp4"), SinkKind::video_file);
}

TEST(OpenSource, RealVideoFileReportsItsFormat) {
  Config config = Config::defaults();
  auto src = open_source(testing::shared("data/real/dance_1080p30.mp4").string(), config);
  EXPECT_EQ(src->info().width, 1920);
  EXPECT_EQ(src->info().height, 1080);
  EXPECT_DOUBLE_EQ(src->info().fps.value(), 30.0);
  EXPECT_FALSE(src->info().live);
  EXPECT_THAT(src->info().pixel_format, HasSubstr("avc1"));
  cv::Mat m;
  FrameMeta meta;
  ASSERT_TRUE(src->read(m, meta));
  EXPECT_EQ(m.type(), CV_8UC3);
}

// 4 KiB in the middle of an mp4 overwritten: FFmpeg cannot decode the frame there, and the reads
// after it go on. The frames it can decode all come out, the lost one is counted as corrupt, and
// nothing is silently dropped (before, the input ended at the damaged frame: half the clip lost).
TEST(VideoFileSource, ADamagedFrameInTheMiddleIsSkippedAndCountedNotTheEnd) {
  testing::TempDir dir;
  const std::string clip = (dir / "clip.mp4").string();
  {
    VideoFileSource vtest(testing::shared("data/real/vtest.avi").string());
    cv::VideoWriter writer(clip, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10,
                           {vtest.info().width, vtest.info().height});
    ASSERT_TRUE(writer.isOpened());
    cv::Mat frame;
    FrameMeta meta;
    for (int i = 0; i < 40 && vtest.read(frame, meta); ++i) writer.write(frame);
  }
  {
    std::fstream file(clip, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(std::filesystem::file_size(clip) / 2));
    const std::string damage(4096, '\xff');
    file.write(damage.data(), static_cast<std::streamsize>(damage.size()));
  }
  VideoFileSource damaged(clip);
  ASSERT_EQ(damaged.info().frame_count, 40);
  int64_t frames = 0, corrupt = 0;
  cv::Mat frame;
  FrameMeta meta;
  while (damaged.read(frame, meta)) {
    ++frames;
    corrupt += meta.dropped_corrupt;
  }
  EXPECT_EQ(frames + corrupt, 40);
  EXPECT_GE(corrupt, 1);
  EXPECT_GE(frames, 36);
}

TEST(OpenSource, Y4mIsRecognisedByItsSignature) {
  testing::TempDir dir;
  auto path = (dir / "stream.bin").string();
  std::ofstream(path) << "YUV4MPEG2 W4 H2 F10:1 C444\nFRAME\n" << std::string(24, '\x80');
  auto src = open_source(path, Config::defaults());
  EXPECT_EQ(src->info().width, 4);
  EXPECT_THAT(src->info().description, HasSubstr("y4m"));
}

TEST(OpenSource, MissingDeviceIsADeviceError) {
  EXPECT_THROW(open_source("/dev/video99", Config::defaults()), DeviceError);
}

TEST(RationalFps, BroadcastRatesAreExact) {
  EXPECT_EQ(rational_fps(29.97002997).num, 30000);
  EXPECT_EQ(rational_fps(29.97002997).den, 1001);
  EXPECT_EQ(rational_fps(50.0).num, 50);
  EXPECT_EQ(rational_fps(12.5).num, 12500);
  EXPECT_FALSE(rational_fps(0).valid());
}

}  // namespace
}  // namespace doppel::io
