// y4m round trips within their bounds on smooth and real frames, and agreement with ffmpeg.
#include "y4m_testing.h"

namespace doppel::io {
namespace {

using namespace y4m_testing;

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
