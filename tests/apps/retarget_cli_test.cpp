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

const char* kTall = "gender=1,height=0.6,weight=0.45";
const char* kShort = "gender=0,height=0.4,weight=0.6";

std::string walk() { return quote(shared("assets/mocap/cmu_02_02_walk.bvh").string()); }

TEST(RetargetCli, CarriesAWalkOntoAShorterBodyAndReportsTable2Figures) {
  TempDir dir;
  const Shell r = sh(std::string("$DOPPEL retarget -q --motion ") + walk() + " --source-shape " + kTall +
                         " --target-shape " + kShort + " --out " + quote((dir / "short.bvh").string()) +
                         " --report " + quote((dir / "r.json").string()),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  // The 299-frame take at 120 fps, every fourth frame.
  const io::Bvh out = io::read_bvh(dir / "short.bvh");
  EXPECT_EQ(out.frame_count(), 75);
  EXPECT_NEAR(out.frame_time, 1.0 / 30, 1e-6);
  const nlohmann::json j = read_json(dir / "r.json");
  EXPECT_EQ(j["mode"], "offline");
  EXPECT_EQ(j["frames"], 75);
  const auto& feet = j["constraints"]["feet_3d"];
  EXPECT_GT(feet["samples"].get<int>(), 50);
  EXPECT_LT(feet["retarget_cm"]["mean"].get<double>(), 2.0);
  EXPECT_GE(feet["start_cm"]["mean"].get<double>(), 5 * feet["retarget_cm"]["mean"].get<double>());
  EXPECT_LT(feet["retarget_px"]["mean"].get<double>(), 3.0);
  EXPECT_GE(j["velocity_correlation"].get<double>(), 0.95);
  EXPECT_LT(j["foot_drift_cm"]["max"].get<double>(), 1.0);
  EXPECT_NEAR(j["target"]["stature_m"].get<double>(), 1.52, 0.01);
  EXPECT_LT(j["path_scale"].get<double>(), 0.9);  // the shorter body's root path is shorter
}

TEST(RetargetCli, StreamsWithALookaheadAndHonoursAConstraintsFile) {
  TempDir dir;
  // The right wrist where the source's was, frames 20–30, and the target in the source's footprints
  // (unscaled, so that the source's hand is within the target's reach).
  std::ofstream(dir / "c.json") << R"({"constraints": [{"name": "touch", "joint": "right_wrist", "frames": [20, 30],
                                      "kind": "3d", "position": "source"}]})";
  const Shell r = sh(std::string("$DOPPEL retarget -q --motion ") + walk() + " --source-shape " + kTall +
                         " --target-shape " + kShort + " --lookahead 15 --set retarget.scale_path=false --constraints " +
                         quote((dir / "c.json").string()) + " --out " + quote((dir / "short.jsonl").string()) +
                         " --report " + quote((dir / "r.json").string()),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = read_json_lines(dir / "short.jsonl");
  ASSERT_EQ(lines.size(), 75u);
  EXPECT_EQ(lines[25]["constraints"].get<int>() >= 1, true);
  EXPECT_EQ(lines[25]["joints"].size(), 24u);
  const nlohmann::json j = read_json(dir / "r.json");
  EXPECT_EQ(j["mode"], "streaming");
  EXPECT_EQ(j["lookahead"], 15);
  EXPECT_EQ(j["constraints"]["file_3d"]["samples"], 11);
  EXPECT_LT(j["constraints"]["file_3d"]["retarget_cm"]["mean"].get<double>(), 1.0);
  EXPECT_GT(j["solve_ms_per_frame"]["p95"].get<double>(), 0.0);
}

TEST(RetargetCli, BadInputIsAClearError) {
  TempDir dir;
  Shell r = sh(std::string("$DOPPEL retarget --motion ") + quote((dir / "none.bvh").string()) + " --target-shape " +
                   kShort + " --out " + quote((dir / "o.bvh").string()),
               dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.bvh"));
  r = sh(std::string("$DOPPEL retarget --motion ") + walk() + " --target-shape " + kShort + " --out o.txt", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("o.txt"));
  r = sh(std::string("$DOPPEL retarget --motion ") + walk() + " --target-shape " + kShort + " --lookahead 60 --out " +
             quote((dir / "o.bvh").string()),
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("lookahead"));
  std::ofstream(dir / "bad.json") << R"({"constraints": [{"name": "box", "joint": "left_wirst", "frames": [1, 2],
                                        "kind": "3d", "position": "source"}]})";
  r = sh(std::string("$DOPPEL retarget --motion ") + walk() + " --target-shape " + kShort + " --constraints " +
             quote((dir / "bad.json").string()) + " --out " + quote((dir / "o.bvh").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("bad.json: constraint 0 (\"box\"): unknown joint \"left_wirst\""));
  std::ofstream(dir / "late.json") << R"({"constraints": [{"joint": "head", "frames": [70, 80], "kind": "3d",
                                         "position": "source"}]})";
  r = sh(std::string("$DOPPEL retarget --motion ") + walk() + " --target-shape " + kShort + " --constraints " +
             quote((dir / "late.json").string()) + " --out " + quote((dir / "o.bvh").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("late.json: constraint 0"));
}

}  // namespace
}  // namespace doppel::testing
