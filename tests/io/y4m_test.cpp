// The y4m header, Y4mSource and Y4mSink: formats, errors, round trips and ffmpeg agreement.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "io/y4m.h"
#include "io/y4m_sink.h"
#include "io/y4m_source.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;

using doppel::testing::TempDir;

std::vector<uint8_t> bytes(std::string_view s) {
  return {s.begin(), s.end()};
}

std::string text(const std::vector<uint8_t>& b) {
  return {b.begin(), b.end()};
}

// A stream of `frames` frames whose planes are all `fill`.
std::string stream(const std::string& header, int frames, size_t frame_bytes, char fill = 'P') {
  std::string s = header;
  for (int i = 0; i < frames; ++i) s += "FRAME\n" + std::string(frame_bytes, fill);
  return s;
}

// Keeps the bytes alive for as long as the source reads them.
struct MemorySource {
  explicit MemorySource(std::string s, std::string name = "clip.y4m")
      : data(bytes(s)), source(std::make_unique<MemoryReader>(data, std::move(name))) {}
  std::vector<uint8_t> data;
  Y4mSource source;
};

std::string error_of(const std::string& s) {
  try {
    MemorySource m(s);
    cv::Mat bgr;
    FrameMeta meta;
    while (m.source.read(bgr, meta)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

int count_frames(Y4mSource& source) {
  cv::Mat bgr;
  FrameMeta meta;
  int n = 0;
  while (source.read(bgr, meta)) ++n;
  return n;
}

std::vector<uint8_t> write_y4m(const std::vector<cv::Mat>& frames, const std::string& chroma,
                               Rational fps = {25, 1}) {
  auto writer = std::make_unique<MemoryWriter>();
  const MemoryWriter& out = *writer;
  Y4mSink sink(std::move(writer), chroma);
  VideoInfo info;
  info.width = frames.empty() ? 0 : frames[0].cols;
  info.height = frames.empty() ? 0 : frames[0].rows;
  info.fps = fps;
  sink.open(info);
  for (const auto& f : frames) sink.write(f);
  sink.close();
  return out.bytes();
}

std::vector<cv::Mat> read_y4m(const std::vector<uint8_t>& data) {
  Y4mSource source(std::make_unique<MemoryReader>(data));
  std::vector<cv::Mat> frames;
  cv::Mat bgr;
  FrameMeta meta;
  while (source.read(bgr, meta)) frames.push_back(bgr.clone());
  return frames;
}

VideoInfo info_of(int w, int h) {
  VideoInfo info;
  info.width = w;
  info.height = h;
  info.fps = {25, 1};
  return info;
}

cv::Mat random_bgr(int w, int h, uint64_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Gradients and slow waves: what 4:2:0 is designed for.
cv::Mat smooth_bgr(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(127.5 + 100 * std::sin(2 * CV_PI * x / 160) *
                                                           std::cos(2 * CV_PI * y / 90)),
                    cv::saturate_cast<uint8_t>(20 + 200.0 * x / (w - 1)),
                    cv::saturate_cast<uint8_t>(127.5 + 110 * std::sin(2 * CV_PI * (x + y) / 230)));
    }
  }
  return m;
}

cv::Mat real_frame() {
  cv::VideoCapture cap(doppel::testing::shared("data/real/vtest.avi").string());
  cv::Mat frame;
  if (cap.isOpened()) cap.read(frame);
  return frame;
}

struct Diff {
  double max = 0, mean = 0;
};

Diff diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return {cv::norm(d, cv::NORM_INF), (m[0] + m[1] + m[2] + m[3]) / d.channels()};
}

Diff diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  return diff(cv::Mat(1, static_cast<int>(a.size()), CV_8UC1, const_cast<uint8_t*>(a.data())),
              cv::Mat(1, static_cast<int>(b.size()), CV_8UC1, const_cast<uint8_t*>(b.data())));
}

// ---------------------------------------------------------------------------- header

TEST(Y4mHeaderTest, ParsesEveryParameter) {
  const Y4mHeader h = parse_y4m_header(
      " W1920 H1080 F30000:1001 It A128:117 C420mpeg2 XYSCSS=420MPEG2 XCOLORRANGE=FULL", "in");
  EXPECT_EQ(h.width, 1920);
  EXPECT_EQ(h.height, 1080);
  EXPECT_EQ(h.fps.num, 30000);
  EXPECT_EQ(h.fps.den, 1001);
  EXPECT_EQ(h.interlace, 't');
  EXPECT_EQ(h.aspect.num, 128);
  EXPECT_EQ(h.aspect.den, 117);
  EXPECT_EQ(h.chroma, Chroma::c420mpeg2);
  EXPECT_FALSE(h.alpha);
  EXPECT_TRUE(h.full_range);
  EXPECT_EQ(h.extensions, (std::vector<std::string>{"YSCSS=420MPEG2", "COLORRANGE=FULL"}));
  EXPECT_EQ(y4m_frame_bytes(h), 3110400u);
}

TEST(Y4mHeaderTest, OptionalParametersHaveDefaults) {
  const Y4mHeader h = parse_y4m_header(" W4 H2", "in");
  EXPECT_EQ(h.chroma, Chroma::c420jpeg);
  EXPECT_FALSE(h.fps.valid());
  EXPECT_FALSE(h.full_range);
  EXPECT_EQ(h.interlace, '?');
  EXPECT_FALSE(parse_y4m_header(" W4 H2 F0:0", "in").fps.valid());
  EXPECT_EQ(parse_y4m_header(" W4 H2 C420", "in").chroma, Chroma::c420jpeg);
  EXPECT_FALSE(parse_y4m_header(" W4 H2 XCOLORRANGE=FULL XCOLORRANGE=LIMITED", "in").full_range);
}

TEST(Y4mHeaderTest, AlphaPlaneCountsInTheFrameSize) {
  const Y4mHeader h = parse_y4m_header(" W4 H2 C444alpha", "in");
  EXPECT_EQ(h.chroma, Chroma::c444);
  EXPECT_TRUE(h.alpha);
  EXPECT_EQ(y4m_frame_bytes(h), 32u);
  EXPECT_EQ(y4m_frame_bytes(parse_y4m_header(" W5 H3 Cmono", "in")), 15u);
  EXPECT_EQ(y4m_frame_bytes(parse_y4m_header(" W5 H3 C422", "in")), 33u);
}

TEST(Y4mHeaderTest, BadParametersAreNamed) {
  const std::pair<std::string, std::string> cases[] = {
      {" H2", "in.y4m: y4m header has no W (width)"},
      {" W4", "in.y4m: y4m header has no H (height)"},
      {" W0 H2", "in.y4m: bad y4m header value \"W0\" (width must be 1..16384)"},
      {" W4 H16385", "in.y4m: bad y4m header value \"H16385\" (height must be 1..16384)"},
      {" W-4 H2", "in.y4m: bad y4m header value \"W-4\" (width must be 1..16384)"},
      {" W4x H2", "in.y4m: bad y4m header value \"W4x\" (width must be 1..16384)"},
      {" W4 H2 F30",
       "in.y4m: bad y4m header value \"F30\" (frame rate must be F<num>:<den>, both positive, or "
       "F0:0)"},
      {" W4 H2 F30:0",
       "in.y4m: bad y4m header value \"F30:0\" (frame rate must be F<num>:<den>, both positive, or "
       "F0:0)"},
      {" W4 H2 Ix",
       "in.y4m: bad y4m header value \"Ix\" (interlacing must be one of Ip It Ib Im I?)"},
      {" W4 H2 A1", "in.y4m: bad y4m header value \"A1\" (pixel aspect must be A<num>:<den>)"},
      {" W4 H2 C420p10",
       "in.y4m: unsupported y4m chroma \"C420p10\": only 8-bit samples are supported"},
      {" W4 H2 Cmono16",
       "in.y4m: unsupported y4m chroma \"Cmono16\": only 8-bit samples are supported"},
      {" W4 H2 C411",
       "in.y4m: unsupported y4m chroma \"C411\" (supported: 420jpeg, 420mpeg2, 420paldv, 420, 422, "
       "444, 444alpha, mono)"},
      {" W4 H2 Q7", "in.y4m: unknown y4m header tag \"Q\" in \"Q7\""},
      {" W4 H2 \x01", "in.y4m: unknown y4m header tag \"\\x01\" in \"\\x01\""},
      {" W16384 H16384 C444",
       "in.y4m: y4m frames of 16384x16384 C444 need 768 MiB, more than the 256 MiB limit"},
  };
  for (const auto& [params, message] : cases) {
    try {
      parse_y4m_header(params, "in.y4m");
      ADD_FAILURE() << "accepted " << params;
    } catch (const InputError& e) {
      EXPECT_EQ(e.what(), message);
    }
  }
}

TEST(Y4mHeaderTest, FormatsWhatItParses) {
  for (std::string params : {" W96 H64 F10:1 Ip A1:1 C420jpeg XYSCSS=420JPEG",
                             " W5 H3 F30000:1001 Ib A0:0 C444alpha", " W8 H8 F0:0 I? A1:1 Cmono"}) {
    EXPECT_EQ(format_y4m_header(parse_y4m_header(params, "in")), "YUV4MPEG2" + params + "\n");
  }
}

TEST(Y4mHeaderTest, ChromaNamesRoundTrip) {
  for (std::string name : {"420jpeg", "420mpeg2", "420paldv", "422", "444", "mono"}) {
    auto c = y4m_chroma_from_name(name);
    ASSERT_TRUE(c) << name;
    EXPECT_EQ(y4m_chroma_name(*c), name);
  }
  EXPECT_FALSE(y4m_chroma_from_name("420"));
  EXPECT_FALSE(y4m_chroma_from_name("444alpha"));
}

TEST(Y4mHeaderTest, QuotesBytesForMessages) {
  EXPECT_EQ(quote_bytes(std::string_view("a\"\\\n\xff", 5)), "\"a\\\"\\\\\\x0a\\xff\"");
  EXPECT_EQ(quote_bytes(std::string(40, 'x')), "\"" + std::string(32, 'x') + "\"...");
}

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

// ---------------------------------------------------------------------------- round trips

// y4m 4:4:4 -> BGR -> y4m 4:4:4 reproduces every byte of in-gamut content.
TEST(Y4mRoundTripTest, Yuv444IsExactForInGamutContent) {
  std::vector<cv::Mat> frames = {random_bgr(1920, 1080, 5)};
  const cv::Mat real = real_frame();
  if (!real.empty()) frames.push_back(real);
  for (const auto& f : frames) {
    const auto first = write_y4m({f}, "444");  // in gamut: made from RGB
    const auto decoded = read_y4m(first);
    ASSERT_EQ(decoded.size(), 1u);
    const auto second = write_y4m(decoded, "444");
    EXPECT_TRUE(first == second) << f.cols << "x" << f.rows;
    const Diff d = diff(decoded[0], f);
    std::printf("[ 4:4:4 ] %dx%d BGR -> y4m -> BGR: max %.0f, mean %.3f\n", f.cols, f.rows, d.max,
                d.mean);
    EXPECT_LE(d.max, 2);
  }
  if (real.empty()) GTEST_SKIP() << "vtest.avi is not readable here; checked the random image only";
}

// 4:2:0 loses chroma detail, so the bounds depend on content: tight for smooth images, looser
// at the sharp colour edges of a real frame. Re-encoding a decoded frame blurs chroma once
// more (bilinear up, triangle down), which shows at those edges only. The bounds are the
// measured figures (printed) with some margin.
TEST(Y4mRoundTripTest, Yuv420ErrorIsBounded) {
  struct Case {
    const char* what;
    cv::Mat bgr;
    double max_bgr, mean_bgr, max_yuv, mean_yuv;
  };
  std::vector<Case> cases = {{"smooth 1280x720", smooth_bgr(1280, 720), 8, 0.5, 1, 0.01}};
  const cv::Mat real = real_frame();
  if (!real.empty()) cases.push_back({"vtest.avi frame 0", real, 80, 1.0, 16, 0.15});
  for (const auto& c : cases) {
    for (std::string chroma : {"420jpeg", "420mpeg2", "420paldv"}) {
      const auto y4m = write_y4m({c.bgr}, chroma);
      const auto decoded = read_y4m(y4m);
      ASSERT_EQ(decoded.size(), 1u);
      const Diff d = diff(decoded[0], c.bgr);
      const Diff dy = diff(write_y4m(decoded, chroma), y4m);
      std::printf(
          "[ %s ] %s: BGR -> y4m -> BGR max %.0f mean %.3f; y4m -> BGR -> y4m max %.0f mean %.3f\n",
          chroma.c_str(), c.what, d.max, d.mean, dy.max, dy.mean);
      EXPECT_LE(d.max, c.max_bgr) << c.what << " " << chroma;
      EXPECT_LE(d.mean, c.mean_bgr) << c.what << " " << chroma;
      EXPECT_LE(dy.max, c.max_yuv) << c.what << " " << chroma;
      EXPECT_LE(dy.mean, c.mean_yuv) << c.what << " " << chroma;
    }
  }
}

// ---------------------------------------------------------------------------- ffmpeg

bool have_ffmpeg() {
  return std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
}

void run(const std::string& command) {
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// ffmpeg's packed BGR frames of `path`, decoded with extra `scale` options if given.
std::vector<cv::Mat> ffmpeg_bgr(const std::string& path, int w, int h,
                                const std::string& scale = "") {
  const std::string raw = path + ".bgr";
  run("ffmpeg -v error -y -i " + path + (scale.empty() ? "" : " -vf " + scale) +
      " -f rawvideo -pix_fmt bgr24 " + raw);
  const auto data = file_bytes(raw);
  const size_t frame = static_cast<size_t>(w) * h * 3;
  EXPECT_EQ(data.size() % frame, 0u);
  std::vector<cv::Mat> frames;
  for (size_t at = 0; at + frame <= data.size(); at += frame) {
    frames.push_back(cv::Mat(h, w, CV_8UC3, const_cast<uint8_t*>(data.data() + at)).clone());
  }
  return frames;
}

TEST(Y4mFfmpegTest, ReadsWhatFfmpegWrites) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not on PATH";
  TempDir dir;
  struct Case {
    std::string source, pix_fmt, extra, chroma;
    double max, mean;  // bound on the difference to ffmpeg's own conversion to BGR
  };
  // ffmpeg 5.1's default yuv -> bgr24 replicates each chroma sample over the luma pixels it
  // covers, where we interpolate at the sited position (so co-sited layouts also differ by half
  // a pixel). On smooth content (testsrc2 blurred) that is a couple of levels on average; at
  // testsrc2's sharp edges (a large part of a 96x64 frame) up to a full swing, so there only
  // the mean is bounded. Without subsampling the conversions agree to a level.
  const std::string sharp = "testsrc2=size=96x64:rate=10", smooth = sharp + ",gblur=sigma=8";
  const Case cases[] = {
      {sharp, "yuv420p", "", "420jpeg", 255, 8},
      {sharp, "yuv420p", "-chroma_sample_location left", "420mpeg2", 255, 8},
      {sharp, "yuv420p", "-chroma_sample_location topleft", "420paldv", 255, 8},
      {sharp, "yuv422p", "", "422", 255, 6},
      {sharp, "yuvj420p", "", "420jpeg", 255, 8},
      {sharp, "yuv444p", "", "444", 1, 0.05},
      {sharp, "gray", "", "mono", 1, 0.05},
      {smooth, "yuv420p", "", "420jpeg", 24, 2.5},
      {smooth, "yuv420p", "-chroma_sample_location left", "420mpeg2", 24, 2.5},
      {smooth, "yuv420p", "-chroma_sample_location topleft", "420paldv", 24, 2.5},
      {smooth, "yuv422p", "", "422", 24, 2.5},
  };
  for (const auto& c : cases) {
    const std::string path = (dir / (std::to_string(&c - cases) + ".y4m")).string();
    run("ffmpeg -v error -y -f lavfi -i " + c.source + " -frames:v 5 -pix_fmt " + c.pix_fmt + " " +
        c.extra + " -f yuv4mpegpipe " + path);
    Y4mSource source(FdReader::open(path));
    EXPECT_EQ(source.info().pixel_format, "y4m C" + c.chroma);
    EXPECT_EQ(source.info().width, 96);
    EXPECT_EQ(source.info().height, 64);
    EXPECT_EQ(source.info().fps.value(), 10);
    const auto theirs = ffmpeg_bgr(path, 96, 64);
    ASSERT_EQ(theirs.size(), 5u);
    cv::Mat ours;
    FrameMeta meta;
    Diff worst;
    int n = 0;
    for (; source.read(ours, meta); ++n) {
      ASSERT_LT(n, 5);
      const Diff d = diff(ours, theirs[n]);
      worst.max = std::max(worst.max, d.max);
      worst.mean = std::max(worst.mean, d.mean);
    }
    EXPECT_EQ(n, 5) << c.pix_fmt;
    std::printf("[ %s %s %s ] ours vs ffmpeg bgr24: max %.0f, mean %.3f\n", c.source.c_str(),
                c.pix_fmt.c_str(), c.chroma.c_str(), worst.max, worst.mean);
    EXPECT_LE(worst.max, c.max) << c.source << " " << c.pix_fmt << " " << c.chroma;
    EXPECT_LE(worst.mean, c.mean) << c.source << " " << c.pix_fmt << " " << c.chroma;
  }
}

// Told where the chroma sits and to interpolate it, ffmpeg agrees with us: this checks the
// horizontal siting. The image varies only across, because ffmpeg 5.1 interpolates 4:2:0
// chroma vertically as if sited on odd luma rows whatever in_v_chr_pos says (vertical siting
// is checked against the model in yuv_test.cpp).
TEST(Y4mFfmpegTest, AgreesWithFfmpegsInterpolationAtTheSameSiting) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not on PATH";
  TempDir dir;
  struct Case {
    std::string chroma, h_position;
  };
  const Case cases[] = {{"420jpeg", "128"}, {"420mpeg2", "0"}, {"420paldv", "0"}, {"422", "0"}};
  const cv::Mat real = real_frame();
  const cv::Mat row = (real.empty() ? random_bgr(768, 1, 3) : real.row(real.rows / 2)).clone();
  cv::Mat image;
  cv::repeat(row, 64, 1, image);
  for (const auto& c : cases) {
    const std::string path = (dir / (c.chroma + ".y4m")).string();
    const auto y4m = write_y4m({image}, c.chroma);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(y4m.data()), y4m.size());
    const auto theirs = ffmpeg_bgr(
        path, image.cols, image.rows,
        "scale=in_h_chr_pos=" + c.h_position + ":flags=bilinear+accurate_rnd+full_chroma_int");
    ASSERT_EQ(theirs.size(), 1u);
    const Diff d = diff(read_y4m(y4m)[0], theirs[0]);
    std::printf("[ %s ] ours vs ffmpeg bilinear at the same siting: max %.0f, mean %.3f\n",
                c.chroma.c_str(), d.max, d.mean);
    EXPECT_LE(d.max, 2) << c.chroma;
    EXPECT_LE(d.mean, 0.1) << c.chroma;
  }
}

TEST(Y4mFfmpegTest, FfmpegReadsWhatWeWrite) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not on PATH";
  TempDir dir;
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 5; ++i) frames.push_back(smooth_bgr(97, 63));  // odd sizes on purpose
  for (std::string chroma : {"420jpeg", "420mpeg2", "420paldv", "422", "444", "mono"}) {
    const std::string path = (dir / (chroma + ".y4m")).string();
    const auto y4m = write_y4m(frames, chroma, {30000, 1001});
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(y4m.data()), y4m.size());
    run("ffmpeg -v error -i " + path + " -f null -");
    const auto theirs = ffmpeg_bgr(path, 97, 63);
    ASSERT_EQ(theirs.size(), 5u) << chroma;
    cv::Mat expected = frames[0];
    if (chroma == "mono") {
      cv::Mat grey;
      cv::cvtColor(frames[0], grey, cv::COLOR_BGR2GRAY);
      cv::cvtColor(grey, expected, cv::COLOR_GRAY2BGR);
    }
    const Diff d = diff(theirs[4], expected);
    std::printf("[ %s ] ffmpeg's decoding of our y4m vs the source image: max %.0f, mean %.3f\n",
                chroma.c_str(), d.max, d.mean);
    EXPECT_LE(d.max, 12) << chroma;
    EXPECT_LE(d.mean, 2.5) << chroma;
  }
}

}  // namespace
}  // namespace doppel::io
