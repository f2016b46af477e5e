// End-to-end: `doppel detect` on the real photo and clips, through the pipeline, writing JSONL,
// OpenPose JSON and annotated frames; and the tracker through every frame of every real clip
// (WholeClip: the slow ones, which the sanitizer targets leave out).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Runs the tracking Detect path over the whole clip and checks that every frame comes out, in
// order; returns the fraction of frames with a person.
double expect_every_frame_tracked(const std::string& file) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/" + file).string());
  const int64_t frames = counted_frames(clip, dir);
  if (frames < 0) return 0;
  const fs::path jsonl = dir / "poses.jsonl";
  auto r = sh("$DOPPEL detect -q --input " + clip + " --jsonl " + quote(jsonl.string()), dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const auto lines = read_json_lines(jsonl);
  EXPECT_EQ(int64_t(lines.size()), frames) << file;
  int present = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"], i) << file;
    present += lines[i]["present"].get<bool>();
  }
  const double fraction = lines.empty() ? 0 : double(present) / double(lines.size());
  std::printf("%s: %zu of %lld frames out, person present in %d (%.1f %%)\n", file.c_str(),
              lines.size(), static_cast<long long>(frames), present, 100 * fraction);
  return fraction;
}

TEST(WholeClip, DetectTracksTheDancerThroughEveryFrame) {
  EXPECT_GE(expect_every_frame_tracked("dance_1080p30.mp4"), 0.95);
}

TEST(WholeClip, DetectTracksThroughEveryFrameOfTheStreetHug) {
  EXPECT_GE(expect_every_frame_tracked("street_hug_720p50.avi"), 0.95);
}

TEST(WholeClip, DetectTracksThroughEveryFrameOfVtest) {
  EXPECT_GE(expect_every_frame_tracked("vtest.avi"), 0.4);
}

}  // namespace
}  // namespace doppel::testing
