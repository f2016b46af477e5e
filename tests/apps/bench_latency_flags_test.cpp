// End-to-end: `doppel bench-latency` plays a small clip as a live camera through the whole
// pipeline, once per lookahead, and reports each run; bad flags fail before any run starts.
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli.h"
#include "bench_latency_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

TEST_F(BenchLatencyCli, BadFlagsFailBeforeAnyRun) {
  TempDir dir;
  Shell r = sh(bench("--fps 0"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--fps"));
  r = sh(bench("--seconds -1"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--seconds"));
  // A window of 2 s at 10 fps holds 20 frames: the second lookahead cannot fit, and the first
  // does not run either.
  r = sh(bench("--fps 10 --seconds 1 --lookahead 0 25"), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("lookahead (25 frames)"));
  EXPECT_THAT(r.err, Not(HasSubstr("offered")));
  r = sh("$DOPPEL bench-latency -q -i " + quote(frames().string()) + " --target " +
             quote((dir / "none.doppel").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.doppel"));
}

}  // namespace
}  // namespace doppel::testing
