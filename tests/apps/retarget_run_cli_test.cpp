// End-to-end: `doppel retarget` on real motion capture, and `doppel run --target-shape` on a real
// clip.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "io/bvh.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;

const char* kShort = "gender=0,height=0.4,weight=0.6";

TEST(RetargetRunCli, DrawsTheTargetAndWritesItsMotionWhichRetargetReadsBack) {
  TempDir dir;
  const std::string clip = quote(shared("data/real/dance_1080p30.mp4").string());
  const std::string jsonl = quote((dir / "target.jsonl").string());
  Shell r = sh("$DOPPEL run -q -i " + clip + " --frames 24 --target-shape " + kShort + " --set retarget.lookahead=10" +
                   " --motion-out " + jsonl + " -o " + quote((dir / "out.y4m").string()),
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = read_json_lines(dir / "target.jsonl");
  ASSERT_EQ(lines.size(), 24u);  // nothing lost to the lookahead
  int posed = 0;
  for (const auto& l : lines) posed += l.contains("pose");
  EXPECT_GE(posed, 21);
  EXPECT_EQ(counted_frames(quote((dir / "out.y4m").string()), dir), 24);
  // The target motion is a motion like any other: retarget it back onto the default body.
  r = sh("$DOPPEL retarget -q --motion " + jsonl + " --target-shape height=0.5 --out " +
             quote((dir / "back.bvh").string()),
         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(io::read_bvh(dir / "back.bvh").frame_count(), 24);
}

}  // namespace
}  // namespace doppel::testing
