// The H.264 file sink on synthetic frames: what FFmpeg reads back from the file (frame count,
// size, how close the pixels are), the containers make_sink sends to it, and its errors.
#include "io/h264_sink.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/config.h"
#include "core/error.h"
#include "io/open.h"
#include "testing.h"

namespace doppel::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Frame i: smooth gradients and a square that moves, so that inter prediction has work to do.
cv::Mat frame(int width, int height, int i) {
  cv::Mat m(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      m.at<cv::Vec3b>(y, x) = {static_cast<uchar>(40 + 160 * x / width), static_cast<uchar>(60 + 120 * y / height),
                               static_cast<uchar>((x + y + 4 * i) % 200 + 20)};
  cv::rectangle(m, cv::Rect(8 + 3 * i, height / 3, width / 5, height / 4), cv::Scalar(30, 220, 250), cv::FILLED);
  return m;
}

VideoInfo format(int width, int height) {
  VideoInfo info;
  info.width = width;
  info.height = height;
  info.fps = {30, 1};
  return info;
}

std::vector<cv::Mat> read_back(const fs::path& path) {
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  cv::Mat m;
  while (capture.read(m)) frames.push_back(m.clone());
  return frames;
}

void expect_round_trip(const fs::path& path, int width, int height) {
  constexpr int kFrames = 20;
  H264FileSink sink(path.string(), {});
  sink.open(format(width, height));
  for (int i = 0; i < kFrames; ++i) sink.write(frame(width, height, i));
  sink.close();
  sink.close();  // again: nothing more happens
  const std::vector<cv::Mat> back = read_back(path);
  ASSERT_EQ(back.size(), size_t{kFrames}) << path;  // every frame, none held in the encoder
  // Lossy, its sharp stripes and 4:2:0 chroma the worst case: about 32 dB. Each frame in its
  // place: closer to the frame written there than to either neighbour.
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_EQ(back[i].size(), cv::Size(width, height)) << path << " frame " << i;
    const double own = cv::PSNR(back[i], frame(width, height, i));
    EXPECT_GT(own, 28) << path << " frame " << i;
    for (int j : {i - 1, i + 1})
      if (j >= 0 && j < kFrames) {
        EXPECT_GT(own, cv::PSNR(back[i], frame(width, height, j)) + 3) << path << " frame " << i;
      }
  }
}

TEST(H264FileSink, EveryFrameComesBackAtItsSizeAndCloseToWhatWasWritten) {
  testing::TempDir dir;
  expect_round_trip(dir / "even.mp4", 160, 96);
  expect_round_trip(dir / "even.mkv", 160, 96);
  expect_round_trip(dir / "odd.mp4", 161, 97);  // 4:4:4, which an odd size needs
}

TEST(H264FileSink, MakeSinkSendsH264ContainersHereAndAnExplicitFourccToOpenCv) {
  testing::TempDir dir;
  Config config = Config::defaults();
  auto sink = make_sink((dir / "a.mov").string(), config);
  EXPECT_NE(dynamic_cast<H264FileSink*>(sink.get()), nullptr);
  config.set("output.fourcc=mp4v");
  sink = make_sink((dir / "a.mp4").string(), config);
  EXPECT_EQ(dynamic_cast<H264FileSink*>(sink.get()), nullptr);
  config.set("output.fourcc=auto");
  sink = make_sink((dir / "a.avi").string(), config);
  EXPECT_EQ(dynamic_cast<H264FileSink*>(sink.get()), nullptr);
}

// The message of the E that opening a sink with these options at `path` throws; "" if it opens.
template <class E>
std::string open_error(const fs::path& path, const H264Options& options) {
  try {
    H264FileSink sink(path.string(), options);
    sink.open(format(64, 48));
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

TEST(H264FileSink, BadSettingsAndPathsAreNamed) {
  testing::TempDir dir;
  H264Options slow;
  slow.preset = "glacial";
  const std::string preset = open_error<UsageError>(dir / "a.mp4", slow);
  EXPECT_THAT(preset, HasSubstr("preset \"glacial\""));
  EXPECT_THAT(preset, HasSubstr("output.h264_preset"));
  H264Options odd;
  odd.tune = "cartoon";
  const std::string tune = open_error<UsageError>(dir / "t.mp4", odd);
  EXPECT_THAT(tune, HasSubstr("tune \"cartoon\""));
  EXPECT_THAT(tune, HasSubstr("output.h264_tune"));
  H264Options lossy;
  lossy.crf = 60;
  EXPECT_THROW(H264FileSink((dir / "b.mp4").string(), lossy), UsageError);

  EXPECT_THAT(open_error<OutputError>(dir / "no" / "c.mp4", {}), HasSubstr((dir / "no" / "c.mp4").string()));

  H264FileSink sink((dir / "d.mp4").string(), {});
  sink.open(format(64, 48));
  try {
    sink.write(frame(32, 48, 0));
    ADD_FAILURE() << "wrote a 32x48 frame into a 64x48 stream";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame 0 is 32x48"));
  }
}

}  // namespace
}  // namespace doppel::io
