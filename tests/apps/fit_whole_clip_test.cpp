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

// Runs Detect and Fit over the whole clip; every frame comes out with a status; returns the
// fraction fitted.
double expect_every_frame_fitted(const std::string& file) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/" + file).string());
  const int64_t frames = counted_frames(clip, dir);
  if (frames < 0) return 0;
  const fs::path jsonl = dir / "motion.jsonl", bvh = dir / "motion.bvh";
  auto r = sh("$DOPPEL run -q -i " + clip + " -o null" + with_fit + " --motion-out " + quote(jsonl.string()) +
                  " --motion-out " + quote(bvh.string()),
              dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const auto lines = read_json_lines(jsonl);
  EXPECT_EQ(int64_t(lines.size()), frames) << file;
  int fitted = 0, held = 0, lost = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"], i) << file;
    const std::string status = lines[i]["status"];
    fitted += status == "fitted";
    held += status == "held";
    lost += status == "lost";
    if (status != "lost") {
      EXPECT_EQ(lines[i]["joints"].size(), 24u);
      // In front of the camera, at a distance a person in these clips can be.
      const double z = lines[i]["joints"][0][2];
      EXPECT_GT(z, 0.5) << file << " frame " << i;
      EXPECT_LT(z, 60.0) << file << " frame " << i;
    }
  }
  EXPECT_EQ(fitted + held + lost, int(lines.size()));
  const io::Bvh motion = io::read_bvh(bvh);
  EXPECT_EQ(motion.frame_count(), frames);
  const double fraction = lines.empty() ? 0 : double(fitted) / double(lines.size());
  std::printf("%s: %zu of %lld frames out: fitted %d (%.1f %%), held %d, lost %d\n", file.c_str(), lines.size(),
              static_cast<long long>(frames), fitted, 100 * fraction, held, lost);
  return fraction;
}

TEST(WholeClip, FitFollowsTheDancerThroughEveryFrame) { EXPECT_GE(expect_every_frame_fitted("dance_1080p30.mp4"), 0.9); }

TEST(WholeClip, FitRunsThroughEveryFrameOfTheStreetHug) {
  EXPECT_GE(expect_every_frame_fitted("street_hug_720p50.avi"), 0.8);
}

TEST(WholeClip, FitRunsThroughEveryFrameOfVtest) { EXPECT_GE(expect_every_frame_fitted("vtest.avi"), 0.3); }

}  // namespace
}  // namespace doppel::testing
