// Y4mSource and Y4mSink on byte streams: frames, ends, errors that name the frame, concatenation.
#include "y4m_testing.h"

namespace doppel::io {
namespace {

using namespace y4m_testing;

// ---------------------------------------------------------------------------- source

TEST(Y4mSourceTest, DescribesTheStream) {
  MemorySource m("YUV4MPEG2 W6 H4 F30000:1001 Ip A1:1 C422\n");
  const VideoInfo& info = m.source.info();
  EXPECT_EQ(info.width, 6);
  EXPECT_EQ(info.height, 4);
  EXPECT_EQ(info.fps.num, 30000);
  EXPECT_EQ(info.fps.den, 1001);
  EXPECT_EQ(info.pixel_format, "y4m C422");
  EXPECT_FALSE(info.live);
  EXPECT_EQ(info.frame_count, -1);
  EXPECT_EQ(info.description, "y4m clip.y4m");
  EXPECT_EQ(MemorySource("YUV4MPEG2 W6 H4 F1:1 C420\n").source.info().pixel_format, "y4m C420jpeg");
}

TEST(Y4mSourceTest, HeaderWithoutFramesIsAnEmptyStream) {
  MemorySource m("YUV4MPEG2 W6 H4 F25:1\n");
  cv::Mat bgr;
  FrameMeta meta;
  EXPECT_FALSE(m.source.read(bgr, meta));
  EXPECT_FALSE(m.source.read(bgr, meta));
}

TEST(Y4mSourceTest, MissingFrameRateIsAWarningAnd25Fps) {
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log)));
  MemorySource m("YUV4MPEG2 W6 H4\n");
  spdlog::set_default_logger(previous);
  EXPECT_EQ(m.source.info().fps.num, 25);
  EXPECT_EQ(m.source.info().fps.den, 1);
  EXPECT_THAT(log.str(), HasSubstr("clip.y4m: the y4m header gives no frame rate (F); assuming 25 fps"))
      << log.str();
}

TEST(Y4mSourceTest, ReadsFramesUntilACleanEnd) {
  // 4x2 4:2:0 is 8 luma + 2 x 2 chroma bytes; 235/128/128 is white.
  const std::string white = std::string(8, '\xeb') + std::string(4, '\x80');
  MemorySource m("YUV4MPEG2 W4 H2 F10:1\nFRAME\n" + white + "FRAME Ixyz Q1\n" + white + "FRAME\n" +
                 white);
  cv::Mat bgr;
  FrameMeta meta;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(m.source.read(bgr, meta)) << i;
    EXPECT_EQ(bgr.type(), CV_8UC3);
    EXPECT_EQ(bgr.size(), cv::Size(4, 2));
    EXPECT_EQ(cv::norm(bgr, cv::Mat(2, 4, CV_8UC3, cv::Scalar::all(255)), cv::NORM_INF), 0);
    EXPECT_DOUBLE_EQ(meta.pts, 0.1 * i);
    EXPECT_GT(meta.capture_ns, 0);
  }
  EXPECT_FALSE(m.source.read(bgr, meta));
}

TEST(Y4mSourceTest, ReadsAFileByPath) {
  TempDir dir;
  const auto path = (dir / "clip.y4m").string();
  std::ofstream(path, std::ios::binary) << stream("YUV4MPEG2 W4 H2 F10:1 C444\n", 3, 24);
  Y4mSource source(FdReader::open(path));
  EXPECT_EQ(source.info().description, "y4m " + path);
  EXPECT_EQ(count_frames(source), 3);
}

TEST(Y4mSourceTest, InputThatIsNotY4mIsRejectedByName) {
  EXPECT_EQ(error_of(""), "clip.y4m: empty input");
  EXPECT_EQ(error_of(std::string("RIFF\x10\0\0\0AVI LIST", 16)),
            "clip.y4m: not a YUV4MPEG2 stream (starts with \"RIFF\\x10\\x00\\x00\\x00A\")");
  EXPECT_EQ(error_of("YUV4"), "clip.y4m: not a YUV4MPEG2 stream (starts with \"YUV4\")");
  EXPECT_EQ(error_of("YUV4MPEG2X W4 H2\n"),
            "clip.y4m: not a YUV4MPEG2 stream (starts with \"YUV4MPEG2X W4 H2\")");
  EXPECT_EQ(error_of("YUV4MPEG2 W4 H2"), "clip.y4m: truncated y4m header: no end of line");
  EXPECT_EQ(error_of("YUV4MPEG2 W4 H2 X" + std::string(5000, 'a') + "\n"),
            "clip.y4m: y4m header is longer than 4096 bytes");
  EXPECT_EQ(error_of("YUV4MPEG2 W4 H2 C420p12\n"),
            "clip.y4m: unsupported y4m chroma \"C420p12\": only 8-bit samples are supported");
}

TEST(Y4mSourceTest, FrameErrorsNameTheFrame) {
  const std::string header = "YUV4MPEG2 W4 H2 F10:1\n";
  EXPECT_EQ(error_of(stream(header, 2, 12) + "FRAME\n" + std::string(10, 'P')),
            "clip.y4m: truncated at frame 2: got 10 of 12 bytes");
  EXPECT_EQ(error_of(stream(header, 1, 12) + "FRA"),
            "clip.y4m: truncated at frame 1: incomplete FRAME marker");
  EXPECT_EQ(error_of(stream(header, 1, 12) + "FRAME"),
            "clip.y4m: truncated at frame 1: incomplete FRAME marker");
  EXPECT_EQ(error_of(stream(header, 2, 13)),  // one byte too many in frame 0
            "clip.y4m: missing FRAME marker at frame 1 (found \"PFRAM\")");
  EXPECT_EQ(error_of(stream(header, 0, 0) + "FRAMES\n"),
            "clip.y4m: missing FRAME marker at frame 0 (found \"FRAMES\")");
  EXPECT_EQ(error_of(stream(header, 3, 12) + "FRAME I"),
            "clip.y4m: truncated FRAME line at frame 3: no end of line");
  EXPECT_EQ(error_of(stream(header, 0, 0) + "FRAME " + std::string(5000, 'x')),
            "clip.y4m: FRAME line at frame 0 is longer than 4096 bytes");
}

TEST(Y4mSourceTest, FramesBeforeAnErrorStayValid) {
  const std::string white = std::string(8, '\xeb') + std::string(4, '\x80');
  MemorySource m("YUV4MPEG2 W4 H2 F10:1\nFRAME\n" + white + "FRAME\nshort");
  cv::Mat bgr;
  FrameMeta meta;
  ASSERT_TRUE(m.source.read(bgr, meta));
  const cv::Mat first = bgr.clone();
  EXPECT_THROW(m.source.read(bgr, meta), InputError);
  EXPECT_EQ(cv::norm(bgr, first, cv::NORM_INF), 0);
  EXPECT_EQ(meta.pts, 0.0);
  try {  // and the failure does not turn into a clean end
    m.source.read(bgr, meta);
    ADD_FAILURE() << "a read after the failure succeeded";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "clip.y4m: truncated at frame 1: got 5 of 12 bytes");
  }
}

TEST(Y4mSourceTest, ConcatenatedStreamsOfTheSameFormatContinue) {
  // Y' 235 is white at video levels but 235 of 255 at full range.
  const std::string frame = std::string(8, '\xeb') + std::string(4, '\x80');
  MemorySource m("YUV4MPEG2 W4 H2 F10:1\nFRAME\n" + frame + "FRAME\n" + frame +
                 "YUV4MPEG2 W4 H2 F10:1\n" + "YUV4MPEG2 W4 H2 F25:1 XCOLORRANGE=FULL\nFRAME\n" +
                 frame);
  cv::Mat bgr;
  FrameMeta meta;
  for (int level : {255, 255, 235}) {
    ASSERT_TRUE(m.source.read(bgr, meta));
    EXPECT_EQ(bgr.at<cv::Vec3b>(1, 3), cv::Vec3b(level, level, level));
  }
  EXPECT_DOUBLE_EQ(meta.pts, 0.2);
  EXPECT_FALSE(m.source.read(bgr, meta));
}

TEST(Y4mSourceTest, ConcatenatedStreamsOfAnotherFormatFail) {
  EXPECT_EQ(error_of(stream("YUV4MPEG2 W4 H2\n", 2, 12) + stream("YUV4MPEG2 W6 H2\n", 1, 18)),
            "clip.y4m: frame size changed at frame 2: 4x2 -> 6x2");
  EXPECT_EQ(error_of(stream("YUV4MPEG2 W4 H2\n", 1, 12) + stream("YUV4MPEG2 W4 H2 C444\n", 1, 24)),
            "clip.y4m: chroma layout changed at frame 1: C420jpeg -> C444");
  EXPECT_EQ(error_of(stream("YUV4MPEG2 W4 H2\n", 1, 12) + "YUV4MPEG2 W4\n"),
            "clip.y4m: y4m header has no H (height)");
  EXPECT_EQ(error_of(stream("YUV4MPEG2 W4 H2\n", 1, 12) + "YUV4MPEG"),
            "clip.y4m: missing FRAME marker at frame 1 (found \"YUV4MPEG\")");
}

TEST(Y4mSourceTest, AlphaPlaneIsSkipped) {
  MemorySource m(stream("YUV4MPEG2 W4 H2 F10:1 C444alpha\n", 2, 32, '\x80'));
  EXPECT_EQ(count_frames(m.source), 2);
}

TEST(Y4mSourceTest, TruncatedLargeFrameReportsItsSize) {
  // 8192x8192 4:4:4 frames are 192 MiB, under the limit; only 100 bytes arrive.
  EXPECT_EQ(
      error_of(stream("YUV4MPEG2 W8192 H8192 C444\n", 0, 0) + "FRAME\n" + std::string(100, 'x')),
      "clip.y4m: truncated at frame 0: got 100 of 201326592 bytes");
}

// ---------------------------------------------------------------------------- sink

TEST(Y4mSinkTest, WritesTheHeaderFfmpegWrites) {
  const std::pair<std::string, std::string> cases[] = {
      {"420jpeg", "C420jpeg XYSCSS=420JPEG XCOLORRANGE=LIMITED"},
      {"420mpeg2", "C420mpeg2 XYSCSS=420MPEG2 XCOLORRANGE=LIMITED"},
      {"420paldv", "C420paldv XYSCSS=420PALDV XCOLORRANGE=LIMITED"},
      {"422", "C422 XYSCSS=422 XCOLORRANGE=LIMITED"},
      {"444", "C444 XYSCSS=444 XCOLORRANGE=LIMITED"},
      {"mono", "Cmono XCOLORRANGE=FULL"},
  };
  for (const auto& [name, tail] : cases) {
    const auto out = write_y4m({cv::Mat(64, 96, CV_8UC3, cv::Scalar::all(0))}, name, {30000, 1001});
    const std::string s = text(out);
    EXPECT_EQ(s.substr(0, s.find('\n') + 1),
              "YUV4MPEG2 W96 H64 F30000:1001 Ip A1:1 " + tail + "\n");
  }
}

TEST(Y4mSinkTest, NoFrameRateBecomes25) {
  for (Rational fps : {Rational{0, 1}, Rational{30, 0}, Rational{-30, 1}}) {
    const std::string s = text(write_y4m({}, "444", fps));
    EXPECT_EQ(s, "YUV4MPEG2 W0 H0 F25:1 Ip A1:1 C444 XYSCSS=444 XCOLORRANGE=LIMITED\n");
  }
}

TEST(Y4mSinkTest, UnknownChromaIsAUsageError) {
  try {
    Y4mSink sink(std::make_unique<MemoryWriter>(), "420");
    ADD_FAILURE() << "accepted 420";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(),
                 "config 'output.y4m_chroma' = \"420\" must be one of 420jpeg, "
                 "420mpeg2, 420paldv, 422, 444, mono");
  }
}

TEST(Y4mSinkTest, WritesOneFramePerWrite) {
  const std::vector<cv::Mat> frames(3, random_bgr(6, 4, 1));
  const std::string s = text(write_y4m(frames, "420mpeg2"));
  const size_t header = s.find('\n') + 1, frame = 6 + 24 + 2 * 3 * 2;
  ASSERT_EQ(s.size(), header + 3 * frame);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.substr(header + i * frame, 6), "FRAME\n");
}

TEST(Y4mSinkTest, OddAndZeroSizesWork) {
  const cv::Mat grey(3, 5, CV_8UC3, cv::Scalar::all(90));
  for (std::string chroma : {"420jpeg", "420mpeg2", "420paldv", "422", "444", "mono"}) {
    const auto out = write_y4m({grey, grey}, chroma);
    const auto back = read_y4m(out);
    ASSERT_EQ(back.size(), 2u) << chroma;
    EXPECT_EQ(back[1].size(), grey.size());
    EXPECT_LE(cv::norm(back[1], grey, cv::NORM_INF), 1) << chroma;
  }
  const auto out = text(write_y4m({cv::Mat(), cv::Mat()}, "420jpeg"));
  EXPECT_EQ(out.substr(out.find('\n') + 1), "FRAME\nFRAME\n");
}

TEST(Y4mSinkTest, RejectsFramesOfAnotherSizeOrType) {
  Y4mSink sink(std::make_unique<MemoryWriter>("out.y4m"), "444");
  EXPECT_THROW(sink.write(cv::Mat(2, 2, CV_8UC3)), Error);
  sink.open(info_of(4, 2));
  EXPECT_THROW(sink.write(cv::Mat(2, 2, CV_8UC3)), Error);
  EXPECT_THROW(sink.write(cv::Mat(2, 4, CV_8UC1)), Error);
  EXPECT_NO_THROW(sink.write(cv::Mat(2, 4, CV_8UC3)));
  sink.close();
  EXPECT_THROW(sink.write(cv::Mat(2, 4, CV_8UC3)), Error);
}

class FailingWriter : public ByteWriter {
 public:
  explicit FailingWriter(int ok_writes, int* flushes) : ok_(ok_writes), flushes_(flushes) {}
  void write(const void*, size_t) override {
    if (ok_-- > 0) return;
    if (ok_ == -1) throw BrokenPipe("out: the reader closed the pipe");
    throw OutputError("out: write error: No space left on device");
  }
  void flush() override { ++*flushes_; }
  const std::string& name() const override { return name_; }

 private:
  int ok_;
  int* flushes_;
  std::string name_ = "out";
};

TEST(Y4mSinkTest, WriterErrorsPropagate) {
  int flushes = 0;
  Y4mSink header_fails(std::make_unique<FailingWriter>(0, &flushes), "444");
  EXPECT_THROW(header_fails.open(info_of(4, 2)), BrokenPipe);

  Y4mSink frame_fails(std::make_unique<FailingWriter>(2, &flushes), "420jpeg");
  frame_fails.open(info_of(4, 2));
  const cv::Mat frame(2, 4, CV_8UC3, cv::Scalar::all(7));
  frame_fails.write(frame);
  EXPECT_THROW(frame_fails.write(frame), BrokenPipe);
  EXPECT_THROW(frame_fails.write(frame), OutputError);
  frame_fails.close();
  frame_fails.close();
  EXPECT_EQ(flushes, 1);
}

}  // namespace
}  // namespace doppel::io
