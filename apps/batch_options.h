// The flags `doppel batch` and `doppel bench-paper` share to run their jobs locally or on Slurm,
// and the run itself: the plan to the chosen runner, progress on stderr, problems listed.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "batch/job.h"
#include "batch/report.h"
#include "batch/slurm_runner.h"

namespace doppel::apps {

struct BatchOptions {
  bool slurm = false;
  batch::SlurmOptions slurm_options;
  bool resume = false;
  int jobs = 1;  // local runs at once
  std::string state;
  bool quiet = false;

  // `with_jobs`: also --jobs (bench-paper runs its jobs in-process when local).
  void add_to(CLI::App& command, bool with_jobs);
  // --slurm without sbatch & co. on the PATH, or Slurm flags without --slurm: UsageError.
  void check() const;
  // Runs the plan (locally or on Slurm), printing progress and, at the end, every problem.
  batch::Report run(const batch::Plan& plan, const std::string& what) const;
};

// This process's executable: the doppel the tasks run (it and the models must be where every
// node sees them).
std::string doppel_executable();

}  // namespace doppel::apps
