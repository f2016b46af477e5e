// End-to-end: the doppel binary on real clips and on broken inputs.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

// Shell that waits (up to 60 s) until `path` holds at least `bytes` bytes: the run is under way.
std::string wait_for_bytes(const std::string& path, int64_t bytes) {
  return "for i in $(seq 600); do [ $(stat -c %s " + quote(path) + " 2>/dev/null || echo 0) -ge " +
         std::to_string(bytes) + " ] && break; sleep 0.1; done; ";
}

TEST(Cli, ConsumerGoingAwayEndsQuietlyWith141) {
  TempDir dir;
  auto r = sh("$DOPPEL run -i " + vtest() + " -o - | head -c 100000 >/dev/null; exit ${PIPESTATUS[0]}", dir);
  EXPECT_EQ(r.status, 141);
  EXPECT_THAT(r.err, Not(HasSubstr("error")));
}

TEST(Cli, TruncatedY4mWritesTheFramesBeforeTheCut) {
  TempDir dir;
  auto full = (dir / "full.y4m").string();
  ASSERT_EQ(sh("$DOPPEL run -q -i " + vtest() + " -o " + quote(full) + " --frames 10", dir).status, 0);
  // 768x576 4:2:0 = 663552 bytes per frame plus "FRAME\n"; cut inside frame 7.
  auto header = sh("head -1 " + quote(full) + " | wc -c", dir);
  int64_t cut = std::stoll(header.out) + 7 * (663552 + 6) + 6 + 1000;
  auto cutfile = (dir / "cut.y4m").string();
  ASSERT_EQ(sh("head -c " + std::to_string(cut) + " " + quote(full) + " > " + quote(cutfile), dir).status, 0);
  auto out = (dir / "out.y4m").string();
  auto r = sh("$DOPPEL run -i " + quote(cutfile) + " -o " + quote(out), dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("frame 7"));
  EXPECT_THAT(r.err, HasSubstr("7 frames written"));
  auto count = sh("$DOPPEL probe -i " + quote(out) + " --count --json", dir);
  ASSERT_EQ(count.status, 0) << count.err;
  EXPECT_EQ(nlohmann::json::parse(count.out)["frames_counted"], 7);
}

TEST(Cli, BadInputsGetOneClearLineAndTheDocumentedCode) {
  TempDir dir;
  std::ofstream(dir / "notes.mp4") << "this is not a video\n";
  std::ofstream(dir / "empty.avi");
  std::ofstream(dir / "bad.y4m") << "YUV4MPEG2 W-5 H10\nFRAME\n";
  std::ofstream(dir / "unknown.toml") << "[stream]\nspeed = 3\n";
  struct Case {
    std::string args;
    int status;
    std::string message;
  };
  const std::string d = dir.path().string();
  const std::vector<Case> cases = {
      {"-i " + d + "/missing.mp4 -o null", 3, "missing.mp4: no such file"},
      {"-i " + d + "/notes.mp4 -o null", 3, "notes.mp4: not a video"},
      {"-i " + d + "/empty.avi -o null", 3, "empty.avi: empty file"},
      {"-i " + d + "/bad.y4m -o null", 3, "bad.y4m"},
      {"-i " + vtest() + " -o /nonexistent/dir/out.mp4", 4, "/nonexistent/dir/out.mp4: cannot write"},
      {"-i /dev/video99 -o null", 5, "/dev/video99"},
      {"-i " + vtest() + " -o null --config " + d + "/unknown.toml", 2, "unknown key 'stream.speed'"},
      {"-i " + vtest() + " -o null --set stream.queue_capacity=0", 2, "stream.queue_capacity"},
      {"-i " + vtest() + " -o null --set stream.on_interrupt=never", 2, "stream.on_interrupt"},
  };
  for (const auto& c : cases) {
    auto r = sh("$DOPPEL run " + c.args, dir);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
}

TEST(Cli, SigintFinishesFramesInFlightAndFlushesTheOutput) {
  TempDir dir;
  auto out = (dir / "out.y4m").string();
  auto stats = dir / "stats.json";
  // Paced like a 10 fps camera, the clip would take 80 s; interrupt once a few frames are out.
  auto r = sh("$DOPPEL run -i " + vtest() + " -o " + quote(out) + " --set input.pace=true --stats-json " +
              quote(stats.string()) + " & pid=$!; " + wait_for_bytes(out, 3 * 663558) +
              "kill -INT $pid; wait $pid", dir);
  EXPECT_EQ(r.status, 130) << r.err;
  auto s = read_json(stats);
  EXPECT_EQ(s["end_reason"], "interrupted");
  EXPECT_GE(s["frames_out"].get<int>(), 3);
  EXPECT_LT(s["frames_out"].get<int>(), 795);
  EXPECT_EQ(s["frames_in"], s["frames_out"].get<int>() + s["dropped"].get<int>());
  auto count = sh("$DOPPEL probe -i " + quote(out) + " --count --json", dir);
  ASSERT_EQ(count.status, 0) << count.err;
  EXPECT_EQ(nlohmann::json::parse(count.out)["frames_counted"], s["frames_out"]);
}

TEST(Cli, SigtermExitsWith143) {
  TempDir dir;
  auto out = (dir / "out.y4m").string();
  auto r = sh("$DOPPEL run -q -i " + vtest() + " -o " + quote(out) + " --set input.pace=true & pid=$!; " +
              wait_for_bytes(out, 663558) + "kill -TERM $pid; wait $pid", dir);
  EXPECT_EQ(r.status, 143) << r.err;
}

TEST(Cli, PngSequenceOutAndImageSequenceInRoundTrip) {
  TempDir dir;
  auto pattern = (dir / "frames" / "f%04d.png").string();
  fs::create_directories(dir / "frames");
  // A short clip: the first 30 frames of vtest.avi, via y4m on a pipe into a PNG sequence.
  sh("$DOPPEL run -q -i " + vtest() + " -o - | head -c " + std::to_string(30 * (663552 + 6) + 200) +
     " > " + quote((dir / "short.y4m").string()), dir);
  auto cut = sh("$DOPPEL run -q -i " + quote((dir / "short.y4m").string()) + " -o " + quote(pattern), dir);
  // The cut lands inside frame 30: exit 3, and exactly the 30 frames before it are written.
  EXPECT_EQ(cut.status, 3) << cut.err;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 30);
  auto back = sh("$DOPPEL probe -i " + quote((dir / "frames").string()) + " --count --json", dir);
  ASSERT_EQ(back.status, 0) << back.err;
  auto j = nlohmann::json::parse(back.out);
  EXPECT_EQ(j["frames_counted"], 30);
  EXPECT_EQ(j["width"], 768);
}

// An image path as the output: a photo passes through into it unchanged, one frame of a clip is
// written when asked for, and the whole clip is refused before anything is written.
TEST(Cli, AnImageOutputHoldsAOneFrameRunAndRefusesALongerInput) {
  TempDir dir;
  const std::string photo = shared("data/real/apose/iper_001_11_1_0000.jpg").string();
  const fs::path still = dir / "still.png", first = dir / "first.bmp", refused = dir / "refused.jpg";
  auto r = sh("$DOPPEL run -q -i " + quote(photo) + " -o " + quote(still.string()) + stream_only, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(cv::norm(cv::imread(still.string()), cv::imread(photo), cv::NORM_INF), 0);

  r = sh("$DOPPEL run -q -i " + vtest() + " --frames 1 -o " + quote(first.string()) + stream_only +
             " && $DOPPEL run -q -i " + vtest() + " --frames 1 -o " + quote((dir / "seq").string() + "/") + stream_only,
         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(cv::norm(cv::imread(first.string()), cv::imread((dir / "seq" / "000000.png").string()), cv::NORM_INF), 0);

  r = sh("$DOPPEL run -q -i " + vtest() + " -o " + quote(refused.string()) + stream_only, dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr(refused.string() + ": an image holds one frame and the input has 795"));
  EXPECT_FALSE(fs::exists(refused));
}

TEST(Conservation, RawOutputPrintsTheMatchingFfmpegCommand) {
  TempDir dir;
  auto r = sh("$DOPPEL run -q -i " + vtest() + " -o raw:- --print-ffmpeg" + stream_only + " | wc -c", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::stoll(r.out), 795LL * 768 * 576 * 3);
  EXPECT_THAT(r.err, HasSubstr("ffmpeg -f rawvideo -pix_fmt bgr24 -video_size 768x576 -framerate 10/1 -i -"));
}

// Detect runs by default and leaves the frames as they were; run.overlay=pose draws the pose on
// the dancer: every changed pixel lies around the landmarks `doppel detect` finds there.
TEST(Cli, RunDrawsThePoseOnTheDancerWhenAsked) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/dance_1080p30.mp4").string());
  const fs::path plain = dir / "plain", drawn = dir / "drawn", passthrough = dir / "passthrough";
  for (const auto& [folder, set] : {std::pair{plain, ""}, std::pair{drawn, " --set run.overlay=pose"},
                                    std::pair{passthrough, " --set run.detect=false"}}) {
    auto r = sh("$DOPPEL run -q -i " + clip + " --frames 1 -o " + quote(folder.string() + "/") + set, dir);
    ASSERT_EQ(r.status, 0) << set << "\n" << r.err;
  }
  const cv::Mat p = cv::imread((plain / "000000.png").string()),
                d = cv::imread((drawn / "000000.png").string()),
                t = cv::imread((passthrough / "000000.png").string());
  ASSERT_FALSE(p.empty() || d.empty() || t.empty());
  EXPECT_EQ(cv::norm(p, t, cv::NORM_INF), 0);
  cv::Mat difference, changed;
  cv::absdiff(d, p, difference);
  cv::cvtColor(difference, changed, cv::COLOR_BGR2GRAY);
  // Visibly changed: the faint fringe of the mask's lowest probabilities does not count.
  const cv::Rect overlay = cv::boundingRect(changed > 8);
  ASSERT_GT(overlay.area(), 0) << "the overlay changed nothing";

  const fs::path jsonl = dir / "pose.jsonl";
  auto r = sh("$DOPPEL detect -q -i " + clip + " --frames 1 --jsonl " + quote(jsonl.string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(jsonl);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto pose = nlohmann::json::parse(line);
  std::vector<cv::Point2f> landmarks;
  for (const auto& l : pose["landmarks"])
    landmarks.emplace_back(l[0].get<float>(), l[1].get<float>());
  const cv::Rect person = cv::boundingRect(landmarks);
  // The mask reaches past the landmarks (hair, clothes): a tenth of the person's height around.
  const int margin = person.height / 10;
  const cv::Rect around(person.x - margin, person.y - margin, person.width + 2 * margin,
                        person.height + 2 * margin);
  EXPECT_EQ((overlay & around), overlay) << "overlay " << overlay << " outside the dancer " << person;
  EXPECT_GT(overlay.area(), person.area() / 2);

  auto bad = sh("$DOPPEL run -i " + clip + " -o null --set run.overlay=pose --set run.detect=false", dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("run.overlay"));
}

// A chain the settings make without a stage's input is refused before the first frame, naming the
// setting that asked for the stage and the one its input needs.
TEST(Cli, SettingsThatLeaveAStageWithoutItsInputAreAUsageErrorNamingThem) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/dance_1080p30.mp4").string());
  for (const auto& [set, message] :
       {std::pair{
            " --set run.detect=false --set run.fit=true",
            "run.fit = true reads the person's landmarks (Detect's): it needs run.detect = true"},
        std::pair{" --set run.overlay=target",
                  "run.overlay = \"target\" reads the retargeted target pose (Retarget's): it "
                  "needs run.retarget = true"},
        std::pair{" --set run.fit=true --set run.overlay=target",
                  "run.overlay = \"target\" reads the retargeted target pose (Retarget's): it "
                  "needs run.retarget = true"}}) {
    const auto r =
        sh("$DOPPEL run -i " + clip + " -o " + quote((dir / "out.y4m").string()) + set, dir);
    EXPECT_EQ(r.status, 2) << set;
    EXPECT_THAT(r.err, HasSubstr(message)) << set;
  }
}

}  // namespace
}  // namespace doppel::testing
