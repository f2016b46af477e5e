// The Slurm runner on a real one-node Slurm (scripts/slurm-local.sh) with jobs that are small
// shell commands: each step an array after the one before, every task's end read back, a failure
// keeping the next step from starting, a refused submission passed on. The doppel commands on
// Slurm are tested end to end in tests/apps/slurm_test.cpp.
#include <fstream>

#include <gtest/gtest.h>

#include "batch/slurm_runner.h"
#include "core/error.h"
#include "slurm_cluster.h"
#include "testing.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;

batch::Job shell_job(const fs::path& dir, const std::string& name, const std::string& script) {
  const fs::path output = dir / (name + ".txt"), partial = batch::partial_path(output);
  return {name, {"bash", "-c", script, "job", partial.string(), dir.string()}, output, partial};
}

batch::SlurmOptions quick() {
  batch::SlurmOptions o;
  o.poll = std::chrono::milliseconds(200);
  return o;
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

TEST(SlurmRunner, EachStepRunsAfterTheOneBeforeAndEveryOutputIsInPlace) {
  TempDir dir;
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  batch::Plan plan{dir / "state", {{"first", {}}, {"second", {}}}};
  for (const char* name : {"a", "b", "c"})
    plan.steps[0].jobs.push_back(shell_job(dir.path(), name, std::string("echo ") + name + " > \"$1\""));
  // The second step reads what the first wrote: it runs only once all of it is in place.
  plan.steps[1].jobs.push_back(shell_job(dir.path(), "all", "cat \"$2/a.txt\" \"$2/b.txt\" \"$2/c.txt\" | tr -d '\\n' > \"$1\""));
  std::vector<std::string> progress;
  const batch::Report report = batch::run_slurm(plan, {}, quick(), [&](const std::string& l) { progress.push_back(l); });
  ASSERT_TRUE(report.ok()) << (report.problems(plan).empty() ? "" : report.problems(plan)[0]);
  EXPECT_EQ(report.count(batch::JobState::done), 4);
  EXPECT_EQ(first_line(dir / "all.txt"), "abc");
  EXPECT_FALSE(fs::exists(batch::partial_path(dir / "all.txt")));
  ASSERT_GE(progress.size(), 3u);
  EXPECT_NE(progress[0].find("step first: 3 jobs submitted as Slurm job"), std::string::npos) << progress[0];
  EXPECT_NE(progress[1].find("step second: 1 job submitted as Slurm job"), std::string::npos) << progress[1];
  EXPECT_NE(progress[1].find("(after the step before)"), std::string::npos) << progress[1];
  EXPECT_NE(progress.back().find("4 done, 0 running, 0 waiting, 0 failed"), std::string::npos) << progress.back();

  // --resume with every output in place submits nothing.
  const batch::Report again = batch::run_slurm(plan, {true}, quick(), {});
  EXPECT_EQ(again.count(batch::JobState::complete), 4);
}

TEST(SlurmRunner, AFailedTaskIsReportedAndTheNextStepNeverStarts) {
  TempDir dir;
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  batch::Plan plan{dir / "state", {{"first", {}}, {"second", {}}}};
  plan.steps[0].jobs = {shell_job(dir.path(), "ok", "touch \"$1\""), shell_job(dir.path(), "bad", "exit 3")};
  plan.steps[1].jobs = {shell_job(dir.path(), "later", "touch \"$1\"")};
  const batch::Report report = batch::run_slurm(plan, {}, quick(), {});
  EXPECT_EQ(report.steps[0][0].state, batch::JobState::done);
  EXPECT_EQ(report.steps[0][1].state, batch::JobState::failed);
  EXPECT_EQ(report.steps[0][1].exit_code, 3);
  EXPECT_EQ(report.steps[1][0].state, batch::JobState::not_run) << report.steps[1][0].reason;
  EXPECT_FALSE(fs::exists(dir / "later.txt"));
  EXPECT_EQ(report.exit_code(), 3);
}

TEST(SlurmRunner, ARefusedSubmissionPassesSlurmsMessageOn) {
  TempDir dir;
  SlurmCluster slurm(dir);
  ASSERT_TRUE(slurm.started());
  batch::Plan plan{dir / "state", {{"first", {shell_job(dir.path(), "a", "touch \"$1\"")}}}};
  batch::SlurmOptions o = quick();
  o.partition = "no_such_partition";
  try {
    batch::run_slurm(plan, {}, o, {});
    ADD_FAILURE() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("Slurm refused step first (1 jobs)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid partition"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace doppel::testing
