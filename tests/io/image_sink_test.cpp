// One image as the output, and every sink's refusal of a path it cannot write, before any frame.
#include "io/image_sink.h"

#include <filesystem>
#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/config.h"
#include "core/error.h"
#include "io/open.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

VideoInfo format(int64_t frames, bool live = false) {
  VideoInfo info;
  info.width = 64;
  info.height = 48;
  info.fps = {30, 1};
  info.frame_count = frames;
  info.live = live;
  return info;
}

// A frame no two calls share: a gradient with a square whose place depends on `seed`.
cv::Mat frame(int seed) {
  cv::Mat m(48, 64, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(4 * x), uchar(5 * y), uchar(40 * seed));
  cv::rectangle(m, cv::Rect(4 + 8 * seed, 10, 12, 12), cv::Scalar(255, 255, 255), cv::FILLED);
  return m;
}

std::string first_bytes(const fs::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), std::streamsize(n));
  s.resize(size_t(in.gcount()));
  return s;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

// The message of the UsageError `f` throws; "no error" if it throws none.
std::string usage_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ImageSink, ChosenByTheExtensionUnlessThePathIsASequence) {
  for (const char* spec : {"out.png", "OUT.JPG", "shot.jpeg", "a/b.bmp", "scan.tiff", "scan.tif", "web.webp"}) {
    EXPECT_EQ(sink_kind(spec), SinkKind::image) << spec;
  }
  EXPECT_EQ(sink_kind("frames/%05d.png"), SinkKind::png_sequence);
  EXPECT_EQ(sink_kind("frames/f*.png"), SinkKind::png_sequence);
  EXPECT_EQ(sink_kind("out.mp4"), SinkKind::video_file);
}

// Each format is what its name says (its signature), at the frame's size; the lossless ones hold
// the frame exactly, JPEG within its usual loss.
TEST(ImageSink, AOneFrameInputWritesThatFrameInTheFormatItsNameSays) {
  testing::TempDir dir;
  struct Case {
    std::string name, signature;
    bool lossless;
  };
  for (const Case& c : {Case{"out.png", "\x89PNG\r\n\x1a\n", true}, Case{"out.jpg", "\xff\xd8\xff", false},
                        Case{"out.bmp", "BM", true}, Case{"out.tiff", "II*", true}}) {
    const fs::path path = dir / c.name;
    ImageSink sink(path.string());
    sink.open(format(1));
    sink.write(frame(1));
    sink.close();
    EXPECT_EQ(first_bytes(path, c.signature.size()), c.signature) << c.name;
    const cv::Mat back = cv::imread(path.string(), cv::IMREAD_COLOR);
    ASSERT_EQ(back.size(), cv::Size(64, 48)) << c.name;
    if (c.lossless) {
      EXPECT_EQ(cv::norm(back, frame(1), cv::NORM_INF), 0) << c.name;
    } else {
      EXPECT_GT(cv::PSNR(back, frame(1)), 30) << c.name;
    }
  }
  // Nothing beside them: the hidden partial names were all renamed.
  EXPECT_EQ(names_in(dir.path()).size(), 4u);
}

TEST(ImageSink, AnInputKnownToHoldMoreFramesIsRefusedBeforeTheFirst) {
  testing::TempDir dir;
  const fs::path path = dir / "out.png";
  ImageSink sink(path.string());
  const std::string message = usage_error_of([&] { sink.open(format(795)); });
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("795"));
  EXPECT_THAT(message, HasSubstr((dir / "out").string() + "/%06d.png"));
  EXPECT_THAT(message, HasSubstr("--frames 1"));
  EXPECT_TRUE(names_in(dir.path()).empty());
}

TEST(ImageSink, APipeOfUnknownLengthEndsAtItsSecondFrameKeepingTheFirst) {
  testing::TempDir dir;
  const fs::path path = dir / "out.png";
  ImageSink sink(path.string());
  sink.open(format(-1));
  sink.write(frame(0));
  const std::string message = usage_error_of([&] { sink.write(frame(1)); });
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("frame 1 arrived"));
  EXPECT_EQ(cv::norm(cv::imread(path.string()), frame(0), cv::NORM_INF), 0);
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"out.png"});
}

TEST(ImageSink, ALiveInputKeepsItsLatestFrame) {
  testing::TempDir dir;
  const fs::path path = dir / "snapshot.png";
  ImageSink sink(path.string());
  sink.open(format(-1, /*live=*/true));
  for (int i = 0; i < 4; ++i) {
    sink.write(frame(i));
    EXPECT_EQ(cv::norm(cv::imread(path.string()), frame(i), cv::NORM_INF), 0) << "after frame " << i;
  }
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"snapshot.png"});
}

// Every kind of sink names the path it cannot write, and says so before the first frame: when it
// is made (pipes and y4m files) or opened (the others, once the format is known).
TEST(Sinks, EveryKindRefusesAPathItCannotWriteBeforeTheFirstFrame) {
  testing::TempDir dir;
  const std::string missing = (dir / "no" / "such").string();
  const Config config = Config::defaults();
  struct Case {
    std::string spec, named;
  };
  for (const Case& c : {Case{missing + ".y4m", missing + ".y4m"}, Case{"raw:" + missing + ".rgb", missing + ".rgb"},
                        Case{missing + ".mp4", missing + ".mp4"}, Case{missing + ".avi", missing + ".avi"},
                        Case{missing + "/%05d.png", missing}, Case{missing + ".png", missing + ".png"},
                        Case{"/dev/video99", "/dev/video99"}}) {
    try {
      auto sink = make_sink(c.spec, config);
      sink->open(format(1));
      ADD_FAILURE() << c.spec << ": opened";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.named)) << c.spec;
      EXPECT_TRUE(e.code() == ExitCode::output || e.code() == ExitCode::device) << c.spec << ": " << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir / "no"));
}

}  // namespace
}  // namespace doppel::io
