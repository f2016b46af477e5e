// End-to-end: inputs and outputs that are slow rather than broken. A pipe that pauses for 5 s is
// not the end of the input; a reader of stdout slower than the stream back-pressures a file run
// without losing a frame, while a live (paced) run drops at the source and counts every drop.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// vtest.avi as y4m 4:2:0: 768x576, 663552 bytes per frame plus "FRAME\n".
constexpr int64_t kFrameBytes = 663552 + 6;

// Copies stdin to `path` in 64 KiB blocks with a pause after each (about 1.3 MB/s, two frames a
// second) until the end of the input.
std::string slow_reader(const std::string& path) {
  return "while [ $(dd bs=65536 count=1 iflag=fullblock status=none | tee -a " + quote(path) +
         " | wc -c) -gt 0 ]; do sleep 0.05; done";
}

TEST(StallFaults, APipeThatPausesFor5SecondsIsNotTheEnd) {
  TempDir dir;
  const std::string clip = (dir / "clip.y4m").string(), out = (dir / "out.y4m").string();
  ASSERT_EQ(sh("$DOPPEL run -q -i " + vtest() + " -o " + quote(clip) + " --frames 8", dir).status, 0);
  const std::string cut = std::to_string(3 * kFrameBytes + 1000);  // inside frame 3
  const Shell r = sh("{ head -c " + cut + " " + quote(clip) + "; sleep 5; tail -c +$((" + cut + " + 1)) " +
                         quote(clip) + "; } | $DOPPEL run -q -i - -o " + quote(out),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(counted_frames(quote(out), dir), 8);
}

TEST(StallFaults, ASlowReaderHoldsBackAFileRunWithoutLoss) {
  TempDir dir;
  const std::string out = (dir / "out.y4m").string();
  const auto stats = dir / "stats.json";
  const Shell r = sh("$DOPPEL run -q -i " + vtest() + " -o - --frames 6 --stats-json " + quote(stats.string()) +
                         " | { " + slow_reader(out) + "; }",
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = read_json(stats);
  EXPECT_EQ(s["frames_out"], 6);
  EXPECT_EQ(s["dropped"], 0);
  EXPECT_EQ(counted_frames(quote(out), dir), 6);
}

TEST(StallFaults, ASlowReaderMakesALiveRunDropAndCountAtTheSource) {
  TempDir dir;
  const std::string out = (dir / "out.y4m").string();
  const auto stats = dir / "stats.json";
  // Paced at the clip's 10 fps for 24 frames, against a reader taking two frames a second.
  const Shell r = sh("$DOPPEL run -q -i " + vtest() + " -o - --frames 24 --set input.pace=true --stats-json " +
                         quote(stats.string()) + " | { " + slow_reader(out) + "; }",
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = read_json(stats);
  EXPECT_GT(s["dropped"].get<int>(), 0);
  EXPECT_EQ(s["frames_in"], s["frames_out"].get<int>() + s["dropped"].get<int>());
  EXPECT_EQ(counted_frames(quote(out), dir), s["frames_out"].get<int>());
  EXPECT_THAT(r.err, Not(HasSubstr("error")));
}

}  // namespace
}  // namespace doppel::testing
