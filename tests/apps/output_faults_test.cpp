// End-to-end: the output's medium failing under doppel run — a full device (ENOSPC) and the
// file-size limit (EFBIG) — ends with exit 4 naming the output, and what was written before the
// failure is whole frames a reader can still use.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;

// vtest.avi as y4m 4:2:0: 768x576, 663552 bytes per frame plus "FRAME\n".
constexpr int64_t kFrameBytes = 663552 + 6;

TEST(OutputFaults, AFullDeviceIsAnOutputErrorNamingIt) {
  TempDir dir;
  const Shell r = sh("$DOPPEL run -q -i " + vtest() + " -o y4m:/dev/full --frames 3", dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/dev/full"));
  EXPECT_THAT(r.err, HasSubstr("No space left on device"));
}

TEST(OutputFaults, TheFileSizeLimitEndsTheRunWithTheWholeFramesBeforeIt) {
  TempDir dir;
  const std::string out = (dir / "out.y4m").string();
  // ulimit -f counts 1024-byte blocks: room for three frames and part of a fourth.
  const int64_t limit = 3 * kFrameBytes + kFrameBytes / 2;
  const Shell r = sh("ulimit -f " + std::to_string(limit / 1024) + "; $DOPPEL run -q -i " + vtest() + " -o " +
                         quote(out) + " --frames 10",
                     dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_THAT(r.err, HasSubstr(out));
  EXPECT_THAT(r.err, HasSubstr("File too large"));
  // The partial file: three whole frames, then a cut that doppel's reader names.
  const Shell again = sh("$DOPPEL run -i " + quote(out) + " -o null", dir);
  EXPECT_EQ(again.status, 3) << again.err;
  EXPECT_THAT(again.err, HasSubstr("frame 3"));
  EXPECT_THAT(again.err, HasSubstr("3 frames written"));
  if (have("ffprobe")) {
    EXPECT_EQ(ffprobe_frames(out, dir), 3);
  }
}

// An H.264 MP4 is written in fragments of a second (io/h264_sink): cut by the file-size limit, what
// it holds up to its last whole fragment still plays.
TEST(OutputFaults, AnMp4CutByTheFileSizeLimitPlaysUpToItsLastFragment) {
  if (!have("ffprobe")) GTEST_SKIP() << "ffprobe not installed (scripts/bootstrap.sh installs it)";
  TempDir dir;
  const std::string out = (dir / "out.mp4").string();
  const Shell r = sh("ulimit -f 300; $DOPPEL run -q -i " + vtest() + " -o " + quote(out) + " --frames 400", dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_THAT(r.err, HasSubstr(out));
  EXPECT_THAT(r.err, HasSubstr("File too large"));
  // vtest.avi is 10 fps: a fragment is 10 frames, and 300 KiB hold more than one.
  EXPECT_GE(ffprobe_frames(out, dir), 10);
}

}  // namespace
}  // namespace doppel::testing
