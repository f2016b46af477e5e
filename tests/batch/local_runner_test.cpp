// The local runner: every job runs, at most N at a time; one failure does not stop the others and
// is reported with its exit code and log; a later step does not start after a failure; --resume
// runs only the jobs without their output.
#include <fstream>

#include <gtest/gtest.h>

#include "batch/local_runner.h"
#include "batch/slurm_runner.h"
#include "core/error.h"
#include "testing.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;

// A job that runs `script` in bash with its partial output's path as $1 and the state folder as $2.
batch::Job shell_job(const fs::path& dir, const std::string& name, const std::string& script) {
  const fs::path output = dir / (name + ".txt"), partial = batch::partial_path(output);
  return {name, {"bash", "-c", script, "job", partial.string(), (dir / "marks").string()}, output, partial};
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(LocalRunner, EveryJobRunsAndOneFailureIsReportedWithItsCodeAndLog) {
  TempDir dir;
  batch::Plan plan{dir / "state", {{"s", {}}}};
  for (const char* name : {"a", "b", "c", "d"})
    plan.steps[0].jobs.push_back(shell_job(dir.path(), name, std::string("echo ") + name + " > \"$1\""));
  plan.steps[0].jobs[2] = shell_job(dir.path(), "c", "echo 'no such clip' >&2; exit 3");
  std::vector<std::string> progress;
  const batch::Report report = batch::run_local(plan, {}, 2, [&](const std::string& l) { progress.push_back(l); });
  EXPECT_EQ(report.count(batch::JobState::done), 3);
  EXPECT_EQ(report.count(batch::JobState::failed), 1);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.exit_code(), 3);
  for (const char* name : {"a", "b", "d"}) EXPECT_TRUE(fs::exists(dir / (std::string(name) + ".txt"))) << name;
  EXPECT_FALSE(fs::exists(dir / "c.txt"));
  const std::vector<std::string> problems = report.problems(plan);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("job c (s) failed with exit code 3"), std::string::npos) << problems[0];
  const fs::path log = batch::log_path(plan, plan.steps[0], 2);
  EXPECT_NE(problems[0].find(log.string()), std::string::npos) << problems[0];
  EXPECT_NE(lines_of(log).size(), 0u);
  bool said = false;
  for (const std::string& l : lines_of(log)) said |= l == "no such clip";
  EXPECT_TRUE(said) << "the log holds the job's stderr";
  ASSERT_FALSE(progress.empty());
  EXPECT_NE(progress.back().find("3 done, 0 running, 0 waiting, 1 failed"), std::string::npos) << progress.back();
}

TEST(LocalRunner, RunsAtMostTheGivenNumberOfJobsAtOnce) {
  TempDir dir;
  fs::create_directories(dir / "marks");
  batch::Plan plan{dir / "state", {{"s", {}}}};
  // Each job counts the jobs running beside it (their marks) and records the most it saw.
  for (int i = 0; i < 6; ++i)
    plan.steps[0].jobs.push_back(shell_job(
        dir.path(), "j" + std::to_string(i),
        "touch \"$2/$$\"; sleep 0.3; ls \"$2\" | wc -l > \"$1\"; rm \"$2/$$\""));
  const batch::Report report = batch::run_local(plan, {}, 2, {});
  ASSERT_TRUE(report.ok());
  int most = 0;
  for (const batch::Job& job : plan.steps[0].jobs) most = std::max(most, std::stoi(lines_of(job.output).at(0)));
  EXPECT_EQ(most, 2);
}

TEST(LocalRunner, ALaterStepDoesNotStartAfterAFailure) {
  TempDir dir;
  batch::Plan plan{dir / "state", {{"first", {}}, {"second", {}}}};
  plan.steps[0].jobs = {shell_job(dir.path(), "ok", "touch \"$1\""), shell_job(dir.path(), "bad", "exit 4")};
  plan.steps[1].jobs = {shell_job(dir.path(), "later", "touch \"$1\"")};
  const batch::Report report = batch::run_local(plan, {}, 1, {});
  EXPECT_EQ(report.steps[1][0].state, batch::JobState::not_run);
  EXPECT_FALSE(fs::exists(dir / "later.txt"));
  EXPECT_EQ(report.exit_code(), 4);
}

TEST(LocalRunner, ResumeRunsOnlyTheJobsWithoutTheirOutput) {
  TempDir dir;
  batch::Plan plan{dir / "state", {{"s", {}}}};
  for (const char* name : {"a", "b"})
    plan.steps[0].jobs.push_back(shell_job(dir.path(), name, "echo fresh > \"$1\""));
  std::ofstream(dir / "a.txt") << "kept\n";
  const batch::Report report = batch::run_local(plan, {true}, 1, {});
  EXPECT_EQ(report.steps[0][0].state, batch::JobState::complete);
  EXPECT_EQ(report.steps[0][1].state, batch::JobState::done);
  EXPECT_EQ(lines_of(dir / "a.txt"), std::vector<std::string>{"kept"});
  EXPECT_EQ(lines_of(dir / "b.txt"), std::vector<std::string>{"fresh"});
}

TEST(LocalRunner, AJobKilledBeforeItsRecordIsAFailureWithItsSignal) {
  TempDir dir;
  batch::Plan plan{dir / "state", {{"s", {shell_job(dir.path(), "killed", "echo half > \"$1\"; kill -9 $PPID")}}}};
  const batch::Report report = batch::run_local(plan, {}, 1, {});
  EXPECT_EQ(report.steps[0][0].state, batch::JobState::failed);
  EXPECT_EQ(report.steps[0][0].exit_code, 128 + 9);
  EXPECT_FALSE(fs::exists(dir / "killed.txt"));  // a half output stays under its hidden name only
}

TEST(SlurmRunner, WithoutSbatchOnThePathItSaysSoBeforeAnythingRuns) {
  const std::string path = std::getenv("PATH");
  ::setenv("PATH", "/nonexistent", 1);
  try {
    batch::check_slurm_clients();
    ADD_FAILURE() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("sbatch is not on the PATH"), std::string::npos) << e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
}

}  // namespace
}  // namespace doppel::testing
