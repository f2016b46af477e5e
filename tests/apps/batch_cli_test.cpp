// `doppel batch` refuses a bad job list or bad flags before anything runs, naming the job and
// what is wrong (the runs themselves: slurm_test.cpp).
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A clip, a target folder and a job list of `jobs` (TOML) in `dir`.
fs::path job_list(const TempDir& dir, const std::string& jobs) {
  std::ofstream(dir / "clip.mp4") << "a clip";
  fs::create_directories(dir / "t.doppel");
  std::ofstream(dir / "jobs.toml") << jobs;
  return dir / "jobs.toml";
}

std::string job(const std::string& input, const std::string& target, const std::string& output,
                const std::string& extra = "") {
  return "[[job]]\ninput = \"" + input + "\"\ntarget = \"" + target + "\"\noutput = \"" + output + "\"\n" + extra;
}

Shell batch(const TempDir& dir, const std::string& jobs, const std::string& flags = "") {
  return sh("$DOPPEL batch " + quote(job_list(dir, jobs).string()) + " " + flags, dir);
}

TEST(BatchCli, AMissingInputIsNamedWithItsJob) {
  TempDir dir;
  const Shell r = batch(dir, job("clip.mp4", "t.doppel", "o/a.mp4") + job("gone.mp4", "t.doppel", "o/b.mp4"));
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("jobs.toml, job 2: input " + (dir / "gone.mp4").string() + ": no such file"));
  EXPECT_FALSE(fs::exists(dir / "o"));
  EXPECT_FALSE(fs::exists(dir / "jobs.batch"));  // nothing ran
}

TEST(BatchCli, AMissingTargetIsNamedWithItsJob) {
  TempDir dir;
  const Shell r = batch(dir, job("clip.mp4", "nobody.doppel", "o/a.mp4"));
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("job 1: target " + (dir / "nobody.doppel").string() + ": no such target"));
}

TEST(BatchCli, TwoJobsWritingOneOutputAreRefused) {
  TempDir dir;
  const Shell r = batch(dir, job("clip.mp4", "t.doppel", "o/a.mp4") + job("clip.mp4", "t.doppel", "o/../o/a.mp4"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("job 1 and "));
  EXPECT_THAT(r.err, HasSubstr("job 2 both write " + (dir / "o" / "a.mp4").string()));
}

TEST(BatchCli, AnOutputThatIsAnotherJobsInputIsRefused) {
  TempDir dir;
  std::ofstream(dir / "other.mp4") << "another clip";
  const Shell r = batch(dir, job("clip.mp4", "t.doppel", "other.mp4") + job("other.mp4", "t.doppel", "o/b.mp4"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("job 1 writes " + (dir / "other.mp4").string() + ", the input of "));
}

TEST(BatchCli, AnUnknownKeyAndABadSettingAreNamed) {
  TempDir dir;
  Shell r = batch(dir, job("clip.mp4", "t.doppel", "a.mp4", "ouptut = \"x\"\n"));
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("job 1: unknown key 'ouptut'"));
  r = batch(dir, job("clip.mp4", "t.doppel", "a.mp4", "set = [\"fit.no_such_key=1\"]\n"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("job 1: "));
  EXPECT_THAT(r.err, HasSubstr("fit.no_such_key"));
  r = batch(dir, "[job]\n");
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("no [[job]] entries"));
  r = batch(dir, "[[job]\n");
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("jobs.toml:1:"));
}

TEST(BatchCli, SlurmWithoutSbatchOnThePathSaysSoBeforeAnythingRuns) {
  TempDir dir;
  job_list(dir, job("clip.mp4", "t.doppel", "o/a.mp4"));
  const Shell r = sh("PATH=/nonexistent $DOPPEL batch --slurm " + quote((dir / "jobs.toml").string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--slurm: sbatch is not on the PATH"));
  EXPECT_FALSE(fs::exists(dir / "jobs.batch"));
}

TEST(BatchCli, FlagsThatDoNotGoTogetherAreRefused) {
  TempDir dir;
  job_list(dir, job("clip.mp4", "t.doppel", "o/a.mp4"));
  const std::string list = quote((dir / "jobs.toml").string());
  Shell r = sh("$DOPPEL batch " + list + " --partition p", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("need --slurm"));
  r = sh("$DOPPEL batch", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("give a job list"));
  r = sh("$DOPPEL batch --inputs " + quote((dir / "*.mp4").string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--inputs needs --target and --out-dir"));
  r = sh("$DOPPEL batch --inputs " + quote((dir / "*.avi").string()) + " --target t.doppel --out-dir o", dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("no file matches"));
}

}  // namespace
}  // namespace doppel::testing
