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

TEST(Cli, VersionAndHelp) {
  TempDir dir;
  auto v = sh("$DOPPEL --version", dir);
  EXPECT_EQ(v.status, 0);
  EXPECT_THAT(v.out, HasSubstr("doppel 0."));
  auto h = sh("$DOPPEL run --help", dir);
  EXPECT_EQ(h.status, 0);
  for (const char* flag : {"--input", "--output", "--config", "--set", "--stats-json", "--trace",
                           "--print-ffmpeg", "run.overlay=pose", "Exit codes", "141", "/dev/videoN"}) {
    EXPECT_THAT(h.out, HasSubstr(flag));
  }
  auto bad = sh("$DOPPEL run --input", dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(sh("$DOPPEL", dir).status, 2);
}

TEST(Cli, ProbeReportsTheSource) {
  TempDir dir;
  auto r = sh("$DOPPEL probe -i " + vtest(), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("768x576"));
  EXPECT_THAT(r.out, HasSubstr("fps:          10"));
  EXPECT_THAT(r.out, HasSubstr("pixel format:"));
}

}  // namespace
}  // namespace doppel::testing
