// What became of each job of a batch, and the progress lines a run prints as it goes.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "batch/job.h"

namespace doppel::batch {

enum class JobState {
  waiting,   // not started yet (Slurm: pending)
  running,
  done,      // succeeded: its output is in place
  failed,    // the command failed, or the task was killed (by the scheduler, a signal, a time limit)
  complete,  // its output existed before the run (--resume): not run again
  not_run,   // a job of an earlier step failed, so this step never started
};

struct JobStatus {
  JobState state = JobState::waiting;
  int exit_code = 0;   // of a failed job; 0 when it has none (killed before it could write one)
  std::string reason;  // why it failed or did not run
};

struct Report {
  std::vector<std::vector<JobStatus>> steps;  // [step][job] of the plan

  explicit Report(const Plan& plan);
  int count(JobState state) const;
  bool ok() const { return count(JobState::failed) == 0 && count(JobState::not_run) == 0; }
  // 0 when ok(); else the first failed job's exit code (1 when it has none).
  int exit_code() const;
  std::string counts() const;  // "3 done, 1 running, 6 waiting, 0 failed" (and complete/not run when any)
  // One line per job that failed or did not run: its name, exit code, reason and log.
  std::vector<std::string> problems(const Plan& plan) const;
};

using ProgressFn = std::function<void(const std::string&)>;

// Prints the counts when they change and each failure once, with the seconds since the start.
class Progress {
 public:
  Progress(const Plan& plan, ProgressFn print);
  void update(const Report& report);

 private:
  const Plan& plan_;
  ProgressFn print_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::string last_counts_;
  std::vector<std::string> reported_;
};

}  // namespace doppel::batch
