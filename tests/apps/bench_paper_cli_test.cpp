// End-to-end: `doppel synth` writes the small paired benchmark and `doppel bench-paper` runs the
// paper's protocol on it (the whole pipeline per pair and variant) and writes its tables.
#include <filesystem>
#include <fstream>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string small_config() { return quote((source_dir() / "configs" / "synth_small.toml").string()); }

TEST(BenchPaperCli, ScoresTheSmallBenchmarkInThePapersTables) {
  TempDir dir;
  Shell r = sh("$DOPPEL synth -q --config " + small_config() + " --out " + quote((dir / "data").string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = sh("$DOPPEL bench-paper -q --data " + quote((dir / "data").string()) + " --report " +
             quote((dir / "report").string()) + " --variant method --variant no_constraints --views 4 --texture-size 128",
         dir);
  ASSERT_EQ(r.status, 0) << r.err;

  const nlohmann::json report = [&] {
    std::ifstream in(dir / "report" / "paper.json");
    return nlohmann::json::parse(in);
  }();
  ASSERT_EQ(report["runs"].size(), 4u);  // two ordered pairs of two actors, two variants
  // The actors' statures (1.54 and 1.90 m) are given: each target is built at its own size; the
  // deformation to the masks may add a few centimetres.
  EXPECT_EQ(report["statures"], "given");
  ASSERT_EQ(report["targets"].size(), 2u);
  for (const auto& t : report["targets"])
    EXPECT_NEAR(t["stature_built_m"].get<double>(), t["stature_true_m"].get<double>(), 0.1) << t["actor"];
  std::map<std::string, int> frames;  // per clip, as synth wrote it
  {
    std::ifstream in(dir / "data" / "manifest.json");
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& clip : manifest["clips"])
      frames[clip["name"].get<std::string>()] = clip["frames"].get<int>();
  }
  for (const auto& run : report["runs"]) {
    SCOPED_TRACE(run["source"].get<std::string>() + " -> " + run["target"].get<std::string>() + ", " +
                 run["variant"].get<std::string>());
    const std::string source_clip = run["motion"].get<std::string>() + "_" + run["source"].get<std::string>();
    ASSERT_GT(frames[source_clip], 0);
    EXPECT_EQ(run["frames_in"], frames[source_clip]);
    EXPECT_EQ(run["frames_out"], frames[source_clip]);  // nothing lost
    // The result is the source's scene with a person in it: close to the truth overall, not equal.
    EXPECT_GT(run["ssim"]["mean"].get<double>(), 0.6);
    EXPECT_LT(run["ssim"]["mean"].get<double>(), 1.0);
    EXPECT_GT(run["mse"]["mean"].get<double>(), 0);
    EXPECT_EQ(run["ssim"]["frames"], frames[source_clip]);
    const auto& feet = run["retarget"]["constraints"]["feet_3d"];
    ASSERT_GT(feet["samples"].get<int>(), 0);
    // The method holds the feet where the source's were planted, which direct transfer of a
    // differently sized body misses.
    if (run["variant"] == "method") {
      EXPECT_LT(feet["retarget_px"]["mean"], feet["direct_px"]["mean"]);
    }
    EXPECT_TRUE(fs::exists(dir / "report" / "videos" /
                           (run["motion"].get<std::string>() + "_" + run["target"].get<std::string>() + "_in_" +
                            run["source"].get<std::string>() + "__" + run["variant"].get<std::string>() + ".mkv")));
  }
  EXPECT_TRUE(fs::exists(dir / "report" / "targets" / "alice.doppel" / "manifest.json"));
  std::ifstream md(dir / "report" / "paper.md");
  const std::string tables((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_THAT(tables, HasSubstr("Table 2"));
  EXPECT_THAT(tables, HasSubstr("Table 4"));
  EXPECT_THAT(tables, HasSubstr("| no_constraints | 2 |"));
}

}  // namespace
}  // namespace doppel::testing
