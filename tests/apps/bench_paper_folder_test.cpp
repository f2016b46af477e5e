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

TEST(BenchPaperCli, ABenchmarkFolderItCannotUseIsAClearError) {
  TempDir dir;
  Shell r = sh("$DOPPEL bench-paper -q --data " + quote((dir / "none").string()) + " --report " +
                   quote((dir / "report").string()),
               dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none"));
  fs::create_directories(dir / "data");
  std::ofstream(dir / "data" / "manifest.json") << R"({"format": "something else"})";
  r = sh("$DOPPEL bench-paper -q --data " + quote((dir / "data").string()) + " --report " +
             quote((dir / "report").string()),
         dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("manifest.json"));
  r = sh("$DOPPEL bench-paper -q --data " + quote((dir / "data").string()) + " --report " +
             quote((dir / "report").string()) + " --variant fastest",
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("fastest"));
  r = sh("PATH=/nonexistent $DOPPEL bench-paper -q --data " + quote((dir / "data").string()) + " --report " +
             quote((dir / "report").string()) + " --slurm",
         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--slurm: sbatch is not on the PATH"));
}

}  // namespace
}  // namespace doppel::testing
