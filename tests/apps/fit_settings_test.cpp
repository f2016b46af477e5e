// End-to-end: `doppel run` with the Fit stage on the real clips, its motion outputs and its
// debug view (WholeClip: the slow ones, which the sanitizer targets leave out).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "io/bvh.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string with_fit = " --set run.fit=true";

TEST(FitCli, BadFitSettingsAreClearErrors) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/dance_1080p30.mp4").string());
  auto r = sh("$DOPPEL run -q -i " + clip + " -o null --frames 2" + with_fit + " --set fit.shape=heigth=2", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("heigth"));
  r = sh("$DOPPEL run -q -i " + clip + " -o null --frames 2" + with_fit + " --motion-out " +
             quote((dir / "m.txt").string()),
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("m.txt"));
  r = sh("$DOPPEL run -q -i " + clip + " -o null --frames 2 --set run.detect=false --motion-out " +
             quote((dir / "m.jsonl").string()),
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("run.fit"));
  r = sh("$DOPPEL run -q -i " + clip + " -o null --frames 2" + with_fit + " --set camera.calibration=" +
             quote((dir / "none.yaml").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.yaml"));
}

}  // namespace
}  // namespace doppel::testing
