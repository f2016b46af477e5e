// Runs a batch on this machine: each step's tasks as child processes, at most `jobs` at a time.
#pragma once

#include <optional>
#include <vector>

#include "batch/job.h"
#include "batch/report.h"

namespace doppel::batch {

struct RunOptions {
  bool resume = false;  // skip the jobs whose output exists
};

// Writes the task scripts into plan.state and runs them (bash, SLURM_ARRAY_TASK_ID set as Slurm
// sets it), each task's output in its log. Returns when every job has ended.
Report run_local(const Plan& plan, const RunOptions& options, int jobs, const ProgressFn& progress);

// The state folder made (logs/, exit/) and every step's script written; the jobs each step has
// to run (all, or with `resume` those without their output), their earlier exit records removed.
std::vector<std::vector<size_t>> prepare(const Plan& plan, const RunOptions& options, Report& report);

// A task's exit code from its record; nullopt when there is none (yet).
std::optional<int> read_exit_record(const Plan& plan, const Step& step, size_t job);

}  // namespace doppel::batch
