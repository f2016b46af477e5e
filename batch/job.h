// A batch: independent command lines, each writing one output, run as the tasks of Slurm job
// arrays (slurm_runner.h) or as local processes (local_runner.h). Either way each task runs the
// same generated script (task_script.h), so a job behaves the same on a laptop and on a cluster.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace doppel::batch {

struct Job {
  std::string name;                  // in progress lines and the log's name
  std::vector<std::string> command;  // argv, the program first
  // The job is complete when `output` exists. The command writes `partial` (partial_path()); the
  // task renames it to `output` when the command succeeds, so a task killed half way leaves no
  // half-written file under the output's name.
  std::filesystem::path output, partial;
};

// Jobs that may run at once. A step starts when every job of the step before has succeeded
// (Slurm: --dependency=afterok on the previous step's array).
struct Step {
  std::string name;  // a file name part: letters, digits, '-', '_'
  std::vector<Job> jobs;
};

struct Plan {
  std::filesystem::path state;  // scripts, logs and exit records (on a filesystem the tasks share)
  std::vector<Step> steps;
};

// Where a job writes before the rename: beside the output, hidden, the extension kept (the
// command may choose the format by it): out/a.mp4 -> out/.a.partial.mp4.
std::filesystem::path partial_path(const std::filesystem::path& output);

// Files of the plan's state folder.
std::filesystem::path script_path(const Plan& plan, const Step& step);
std::filesystem::path log_path(const Plan& plan, const Step& step, size_t job);
std::filesystem::path exit_record_path(const Plan& plan, const Step& step, size_t job);

}  // namespace doppel::batch
