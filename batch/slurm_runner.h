// Runs a batch on Slurm: each step one `sbatch --array` of its jobs, after the step before
// (--dependency=afterok), then waits, following the tasks with squeue and scontrol and their own
// exit records (sacct would need an accounting database a small set-up does not have).
#pragma once

#include <chrono>
#include <string>

#include "batch/job.h"
#include "batch/local_runner.h"
#include "batch/report.h"

namespace doppel::batch {

struct SlurmOptions {
  std::string partition;  // sbatch --partition; empty: the cluster's default
  std::string time;       // sbatch --time (per task); empty: the partition's default
  int cpus_per_task = 0;  // sbatch --cpus-per-task; 0: Slurm's default (1)
  std::chrono::milliseconds poll{2000};
};

// Throws UsageError naming the first of sbatch, squeue, scontrol, scancel that is not on the PATH.
void check_slurm_clients();

// Throws UsageError with Slurm's own message when it refuses a submission (the steps submitted
// before it are cancelled); otherwise returns when every task has ended.
Report run_slurm(const Plan& plan, const RunOptions& options, const SlurmOptions& slurm, const ProgressFn& progress);

}  // namespace doppel::batch
