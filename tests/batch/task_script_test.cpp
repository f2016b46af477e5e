// The task script: the command's arguments reach it intact, a success renames the partial output,
// a failure leaves no output under either name, and the exit record is the command's exit code.
#include <fstream>

#include <gtest/gtest.h>

#include "batch/local_runner.h"
#include "batch/process.h"
#include "batch/task_script.h"
#include "testing.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A job whose command runs `script` in bash with the partial output's path as $1.
batch::Job shell_job(const std::string& name, const std::string& script, const fs::path& output) {
  const fs::path partial = batch::partial_path(output);
  return {name, {"bash", "-c", script, "job", partial.string()}, output, partial};
}

int run_task(const batch::Plan& plan, const batch::Step& step, size_t task) {
  fs::create_directories(plan.state / "exit");
  fs::create_directories(plan.state / "logs");
  batch::write_task_script(plan, step);
  const pid_t pid = batch::spawn_logged({"bash", batch::script_path(plan, step).string()},
                                        {{"SLURM_ARRAY_TASK_ID", std::to_string(task)}}, batch::log_path(plan, step, task));
  for (;;)
    if (const auto code = batch::poll_exit(pid)) return *code;
}

TEST(TaskScript, PartialPathIsHiddenBesideTheOutputAndKeepsTheExtension) {
  EXPECT_EQ(batch::partial_path("/o/a.mp4"), fs::path("/o/.a.partial.mp4"));
  EXPECT_EQ(batch::partial_path("/o/t/alice.doppel"), fs::path("/o/t/.alice.partial.doppel"));
}

TEST(TaskScript, ArgumentsArriveIntactAndASuccessRenamesThePartialOutput) {
  TempDir dir;
  const std::string awkward = "it's a \"quoted\" $HOME `x` \\ arg";
  batch::Plan plan{dir / "state", {}};
  batch::Step step{"s", {}};
  step.jobs.push_back({"a", {"bash", "-c", "printf '%s' \"$1\" > \"$2\"", "job", awkward, batch::partial_path(dir / "a.txt").string()},
                       dir / "a.txt", batch::partial_path(dir / "a.txt")});
  plan.steps.push_back(step);
  EXPECT_EQ(run_task(plan, step, 0), 0) << read_file(batch::log_path(plan, step, 0));
  EXPECT_EQ(read_file(dir / "a.txt"), awkward);
  EXPECT_FALSE(fs::exists(batch::partial_path(dir / "a.txt")));
  EXPECT_EQ(batch::read_exit_record(plan, step, 0), 0);
}

TEST(TaskScript, AFailureLeavesNoOutputAndRecordsTheExitCode) {
  TempDir dir;
  batch::Plan plan{dir / "state", {}};
  batch::Step step{"s", {shell_job("half", "echo half > \"$1\"; exit 3", dir / "b.txt")}};
  plan.steps.push_back(step);
  EXPECT_EQ(run_task(plan, step, 0), 3);
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_FALSE(fs::exists(batch::partial_path(dir / "b.txt")));
  EXPECT_EQ(batch::read_exit_record(plan, step, 0), 3);
}

TEST(TaskScript, AFolderOutputReplacesTheOldOneWhole) {
  TempDir dir;
  fs::create_directories(dir / "t.doppel");
  std::ofstream(dir / "t.doppel" / "stale.txt") << "old";
  batch::Plan plan{dir / "state", {}};
  batch::Step step{"s", {shell_job("folder", "mkdir \"$1\" && echo new > \"$1/fresh.txt\"", dir / "t.doppel")}};
  plan.steps.push_back(step);
  EXPECT_EQ(run_task(plan, step, 0), 0);
  EXPECT_TRUE(fs::exists(dir / "t.doppel" / "fresh.txt"));
  EXPECT_FALSE(fs::exists(dir / "t.doppel" / "stale.txt"));
}

TEST(TaskScript, ASucceedingCommandThatWroteNothingFails) {
  TempDir dir;
  batch::Plan plan{dir / "state", {}};
  batch::Step step{"s", {shell_job("nothing", "true", dir / "c.txt")}};
  plan.steps.push_back(step);
  EXPECT_EQ(run_task(plan, step, 0), 4);
  EXPECT_NE(read_file(batch::log_path(plan, step, 0)).find("wrote no"), std::string::npos);
}

TEST(TaskScript, ATaskIndexWithoutAJobIsRefused) {
  TempDir dir;
  batch::Plan plan{dir / "state", {}};
  batch::Step step{"s", {shell_job("one", "touch \"$1\"", dir / "d.txt")}};
  plan.steps.push_back(step);
  EXPECT_EQ(run_task(plan, step, 5), 2);
  EXPECT_FALSE(batch::read_exit_record(plan, step, 5));
}

}  // namespace
}  // namespace doppel::testing
