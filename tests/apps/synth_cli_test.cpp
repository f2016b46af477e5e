// End-to-end: `doppel synth` writes a benchmark folder with its manifest, and refuses a bad
// config with one line naming the key (a missing take and an unwritable folder: tests/eval).
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string small_config() { return quote((source_dir() / "configs" / "synth_small.toml").string()); }

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(SynthCli, WritesTheSmallBenchmark) {
  TempDir dir;
  const Shell r = sh("$DOPPEL synth --out " + quote((dir / "bench").string()) + " --config " + small_config() + " --seed 3", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("clip 6/6 boxing_bruno_in_alice: 16/16 frames"));
  std::ifstream in(dir / "bench" / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["format"], "doppel-synth");
  EXPECT_EQ(m["seed"], 3);
  EXPECT_EQ(m["config"]["seed"], 3);
  EXPECT_EQ(m["motions"][0]["bvh"], "assets/mocap/boxing_toes.bvh");
  ASSERT_EQ(m["clips"].size(), 6u);
  for (const nlohmann::json& c : m["clips"]) {
    const fs::path clip = dir / "bench" / c["dir"].get<std::string>();
    for (const char* f : {"video.mkv", "mask.mkv", "camera.json"}) EXPECT_TRUE(fs::exists(clip / f)) << clip / f;
    std::ifstream truth(clip / "truth.jsonl");
    int lines = 0;
    for (std::string line; std::getline(truth, line);) ++lines;
    EXPECT_EQ(lines, c["frames"].get<int>()) << c["name"];
  }
}

TEST(SynthCli, BadInputIsOneClearLine) {
  TempDir dir;
  write(dir / "typo.toml", "[scene]\ncamera_hieght = [1, 2]\n");
  Shell r = sh("$DOPPEL synth -q --out " + quote((dir / "x").string()) + " --config " + quote((dir / "typo.toml").string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("'scene.camera_hieght' is not a synth config key"));
  EXPECT_FALSE(fs::exists(dir / "x"));
}

}  // namespace
}  // namespace doppel::testing
