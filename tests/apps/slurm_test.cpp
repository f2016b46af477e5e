// End-to-end on a real one-node Slurm (munged, slurmctld, slurmd): `doppel batch --slurm` gives
// the outputs a local `doppel batch` gives, a failed task does not stop the others, a refused
// submission passes Slurm's message on, and `doppel bench-paper --slurm` merges the tables a local
// run writes.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli.h"
#include "slurm_cluster.h"
#include "synthetic_target_file.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kClipFrames = 6;

// Three short clips of the dance (different moments) and a target, as a user's library.
void write_library(const TempDir& dir) {
  fs::create_directories(dir / "clips");
  for (int k = 0; k < 3; ++k) {
    const Shell r = sh("ffmpeg -v error -ss " + std::to_string(k) + " -i " + quote(shared("data/real/dance_1080p30.mp4").string()) +
                           " -frames:v " + std::to_string(kClipFrames) + " -vf scale=480:270 -c:v ffv1 " +
                           quote((dir / "clips" / ("clip" + std::to_string(k) + ".mkv")).string()),
                       dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  write_synthetic_target(dir / "alice.doppel", 128);
}

std::string framemd5(const fs::path& video, const TempDir& dir) {
  const Shell r = sh("ffmpeg -v error -i " + quote(video.string()) + " -f framemd5 - | grep -v '^#'", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return r.out;
}

std::string batch_of_library(const TempDir& dir, const std::string& out, const std::string& extra) {
  return "$DOPPEL batch --inputs " + quote((dir / "clips" / "*.mkv").string()) + " --target " +
         quote((dir / "alice.doppel").string()) + " --out-dir " + quote((dir / out).string()) +
         " --ext mkv --set output.fourcc=FFV1 " + extra;
}

TEST(SlurmBatch, TheClusterGivesTheOutputsOfALocalRunFrameForFrame) {
  TempDir dir;
  write_library(dir);
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  Shell local = sh(batch_of_library(dir, "local", ""), dir);
  ASSERT_EQ(local.status, 0) << local.err;
  EXPECT_THAT(local.err, HasSubstr("3 done, 0 running, 0 waiting, 0 failed"));
  Shell cluster = sh(slurm.env() + " " + batch_of_library(dir, "slurm", "--slurm --cpus-per-task 1 --time 10:00"), dir);
  ASSERT_EQ(cluster.status, 0) << cluster.err;
  EXPECT_THAT(cluster.err, HasSubstr("submitted as Slurm job"));
  EXPECT_THAT(cluster.err, HasSubstr("3 done, 0 running, 0 waiting, 0 failed"));
  for (int k = 0; k < 3; ++k) {
    const std::string name = "clip" + std::to_string(k) + ".mkv";
    SCOPED_TRACE(name);
    EXPECT_EQ(ffprobe_frames((dir / "slurm" / name).string(), dir), kClipFrames);
    EXPECT_EQ(framemd5(dir / "slurm" / name, dir), framemd5(dir / "local" / name, dir));
    EXPECT_FALSE(fs::exists(dir / "slurm" / (".clip" + std::to_string(k) + ".partial.mkv")));
    EXPECT_TRUE(fs::exists(dir / "slurm" / ".doppel-batch" / "logs" / ("run-" + std::to_string(k) + ".log")));
  }
  EXPECT_TRUE(fs::exists(dir / "slurm" / ".doppel-batch" / "run.sh"));

  // An output removed: --resume runs that job only.
  fs::remove(dir / "slurm" / "clip1.mkv");
  cluster = sh(slurm.env() + " " + batch_of_library(dir, "slurm", "--slurm --resume"), dir);
  ASSERT_EQ(cluster.status, 0) << cluster.err;
  EXPECT_THAT(cluster.err, HasSubstr("1 job submitted"));
  EXPECT_THAT(cluster.err, HasSubstr("1 done, 0 running, 0 waiting, 0 failed, 2 complete before"));
  EXPECT_EQ(framemd5(dir / "slurm" / "clip1.mkv", dir), framemd5(dir / "local" / "clip1.mkv", dir));
}

TEST(SlurmBatch, OneFailedTaskDoesNotStopTheOthersAndTheSummaryNamesItsLog) {
  TempDir dir;
  write_library(dir);
  std::ofstream(dir / "clips" / "broken.mkv") << "not a video\n";
  std::ofstream(dir / "jobs.toml") << "set = [\"output.fourcc=FFV1\"]\n"
                                   << "[[job]]\ninput = \"clips/clip0.mkv\"\ntarget = \"alice.doppel\"\noutput = \"out/a.mkv\"\n"
                                   << "[[job]]\ninput = \"clips/broken.mkv\"\ntarget = \"alice.doppel\"\noutput = \"out/b.mkv\"\n"
                                   << "[[job]]\ninput = \"clips/clip2.mkv\"\ntarget = \"alice.doppel\"\noutput = \"out/c.mkv\"\n";
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  const Shell r = sh(slurm.env() + " $DOPPEL batch --slurm " + quote((dir / "jobs.toml").string()), dir);
  EXPECT_EQ(r.status, 3) << r.err;  // the failed job's: its input is not a video
  EXPECT_THAT(r.err, HasSubstr("2 done, 0 running, 0 waiting, 1 failed"));
  EXPECT_THAT(r.err, HasSubstr("job b.mkv (run) failed with exit code 3"));
  EXPECT_THAT(r.err, HasSubstr((dir / "jobs.batch" / "logs" / "run-1.log").string()));
  EXPECT_EQ(ffprobe_frames((dir / "out" / "a.mkv").string(), dir), kClipFrames);
  EXPECT_EQ(ffprobe_frames((dir / "out" / "c.mkv").string(), dir), kClipFrames);
  EXPECT_FALSE(fs::exists(dir / "out" / "b.mkv"));
  EXPECT_FALSE(fs::exists(dir / "out" / ".b.partial.mkv"));
  std::ifstream log(dir / "jobs.batch" / "logs" / "run-1.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("broken.mkv"));  // doppel run's own error, naming the file
}

TEST(SlurmBatch, ASubmissionSlurmRefusesIsAnErrorWithSlurmsMessageAndNothingRuns) {
  TempDir dir;
  write_library(dir);
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  const Shell r = sh(slurm.env() + " " + batch_of_library(dir, "out", "--slurm --partition no_such_partition"), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("Slurm refused step run (3 jobs)"));
  EXPECT_THAT(r.err, HasSubstr("invalid partition"));
  EXPECT_FALSE(fs::exists(dir / "out" / "clip0.mkv"));
  EXPECT_THAT(sh(slurm.env() + " squeue -h", dir).out, Not(HasSubstr("doppel")));
}

// Every figure of paper.json but the wall-clock ones.
nlohmann::json without_timings(nlohmann::json j) {
  for (auto& run : j["runs"]) {
    run.erase("seconds");
    run["retarget"].erase("solve_ms_per_frame");
  }
  return j;
}

TEST(SlurmBenchPaper, TheClusterMergesTheTablesOfALocalRun) {
  TempDir dir;
  Shell r = sh("$DOPPEL synth -q --config " + quote((source_dir() / "configs" / "synth_small.toml").string()) +
                   " --out " + quote((dir / "data").string()),
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string bench = "$DOPPEL bench-paper --data " + quote((dir / "data").string()) +
                            " --variant method --views 4 --texture-size 128 --report ";
  r = sh(bench + quote((dir / "local").string()) + " -q", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  r = sh(slurm.env() + " " + bench + quote((dir / "slurm").string()) + " --slurm", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("step targets: 2 jobs submitted"));
  EXPECT_THAT(r.err, HasSubstr("step runs: 2 jobs submitted"));
  EXPECT_THAT(r.err, HasSubstr("(after the step before)"));
  const nlohmann::json local = read_json(dir / "local" / "paper.json"), cluster = read_json(dir / "slurm" / "paper.json");
  ASSERT_EQ(cluster["runs"].size(), 2u);
  EXPECT_EQ(without_timings(cluster), without_timings(local));
  std::ifstream a(dir / "local" / "paper.md"), b(dir / "slurm" / "paper.md");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(b), {}), std::string(std::istreambuf_iterator<char>(a), {}));
  for (const auto& run : cluster["runs"])
    EXPECT_EQ(run["frames_out"], run["frames_in"]);
  EXPECT_TRUE(fs::exists(dir / "slurm" / "targets" / "alice.doppel" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "slurm" / "slurm" / "logs" / "targets-0.log"));
}

}  // namespace
}  // namespace doppel::testing
