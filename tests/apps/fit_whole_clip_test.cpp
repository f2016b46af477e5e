// End-to-end: `doppel run` with the Fit stage on the real clips, its motion outputs and its
// debug view (WholeClip: the slow ones, which the sanitizer targets leave out).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

struct FitCounts {
  std::vector<std::string> status;  // per frame
  double fraction = 0;              // fitted
  std::vector<nlohmann::json> poses;  // Detect's landmarks per frame, when asked for
};

// Runs Detect and Fit over the whole clip; every frame comes out with a status. With `with_poses`,
// the same run also writes Detect's landmarks (--poses-out).
FitCounts expect_every_frame_fitted(const std::string& file, bool with_poses = false) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/" + file).string());
  const int64_t frames = counted_frames(clip, dir);
  if (frames < 0) return {};
  const fs::path jsonl = dir / "motion.jsonl", bvh = dir / "motion.bvh", poses = dir / "poses.jsonl";
  auto r = sh("$DOPPEL run -q -i " + clip + " -o null" + with_fit + " --motion-out " + quote(jsonl.string()) +
                  " --motion-out " + quote(bvh.string()) + (with_poses ? " --poses-out " + quote(poses.string()) : ""),
              dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const auto lines = read_json_lines(jsonl);
  EXPECT_EQ(int64_t(lines.size()), frames) << file;
  int fitted = 0, held = 0, lost = 0;
  FitCounts counts;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"], i) << file;
    const std::string status = lines[i]["status"];
    counts.status.push_back(status);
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
  counts.fraction = lines.empty() ? 0 : double(fitted) / double(lines.size());
  if (with_poses) counts.poses = read_json_lines(poses);
  std::printf("%s: %zu of %lld frames out: fitted %d (%.1f %%), held %d, lost %d\n", file.c_str(), lines.size(),
              static_cast<long long>(frames), fitted, 100 * counts.fraction, held, lost);
  return counts;
}

TEST(WholeClip, FitFollowsTheDancerThroughEveryFrame) {
  EXPECT_GE(expect_every_frame_fitted("dance_1080p30.mp4").fraction, 0.9);
}

TEST(WholeClip, FitRunsThroughEveryFrameOfTheStreetHug) {
  EXPECT_GE(expect_every_frame_fitted("street_hug_720p50.avi").fraction, 0.8);
}

// Pedestrians walk in and out of view: the truth of which frames have someone to fit is the
// detector's own answer in the same run (--poses-out, what `doppel detect --jsonl` writes). The fit
// should solve nearly every one of those and invent none.
TEST(WholeClip, FitRunsThroughEveryFrameOfVtest) {
  const FitCounts fit = expect_every_frame_fitted("vtest.avi", /*with_poses=*/true);
  const auto& detected = fit.poses;
  ASSERT_EQ(fit.status.size(), detected.size());
  int present = 0, fitted_present = 0, fitted_absent = 0;
  for (size_t i = 0; i < detected.size(); ++i) {
    const bool p = detected[i]["present"].get<bool>(), f = fit.status[i] == "fitted";
    present += p;
    fitted_present += p && f;
    fitted_absent += !p && f;
  }
  std::printf("vtest: someone detected in %d frames, fitted in %d of them and in %d others\n", present,
              fitted_present, fitted_absent);
  ASSERT_GT(present, 0);
  EXPECT_GE(fitted_present, 0.9 * present);
  EXPECT_LE(fitted_absent, 0.01 * double(detected.size()));
}

}  // namespace
}  // namespace doppel::testing
