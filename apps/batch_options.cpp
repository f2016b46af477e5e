#include "apps/batch_options.h"

#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "batch/local_runner.h"
#include "core/error.h"

namespace doppel::apps {

void BatchOptions::add_to(CLI::App& command, bool with_jobs) {
  if (with_jobs)
    command.add_option("--jobs", jobs, "Without --slurm: how many jobs run at once on this machine")
        ->capture_default_str()->check(CLI::Range(1, 256));
  command.add_flag("--slurm", slurm,
                   "Run the jobs on Slurm: one `sbatch --array` per step, then wait for them, following squeue "
                   "and scontrol (the state folder must be on a filesystem the nodes share)");
  command.add_option("--partition", slurm_options.partition, "With --slurm: sbatch --partition (default: the cluster's)");
  command.add_option("--time", slurm_options.time, "With --slurm: sbatch --time, each task's limit (e.g. 30:00)");
  command.add_option("--cpus-per-task", slurm_options.cpus_per_task, "With --slurm: sbatch --cpus-per-task")
      ->check(CLI::Range(1, 1024));
  command.add_flag("--resume", resume,
                   "Run only the jobs whose output does not exist yet (outputs appear under their name only when "
                   "complete, so an interrupted batch resumes where it stopped)");
  command.add_option("--state", state,
                     "Folder for the generated task scripts, the jobs' logs and exit records (default: see below)");
  command.add_flag("-q,--quiet", quiet, "Print only problems, not progress");
}

void BatchOptions::check() const {
  if (slurm) {
    batch::check_slurm_clients();
  } else if (!slurm_options.partition.empty() || !slurm_options.time.empty() || slurm_options.cpus_per_task) {
    throw UsageError("--partition, --time and --cpus-per-task need --slurm");
  }
}

batch::Report BatchOptions::run(const batch::Plan& plan, const std::string& what) const {
  const batch::ProgressFn progress = [&](const std::string& line) {
    if (!quiet) std::fprintf(stderr, "%s: %s\n", what.c_str(), line.c_str());
  };
  const batch::RunOptions options{resume};
  batch::Report report = slurm ? batch::run_slurm(plan, options, slurm_options, progress)
                               : batch::run_local(plan, options, jobs, progress);
  for (const std::string& line : report.problems(plan)) std::fprintf(stderr, "%s: %s\n", what.c_str(), line.c_str());
  std::fprintf(stderr, "%s: %s%s\n", what.c_str(), report.counts().c_str(),
               report.ok() ? "" : fmt::format("; rerun with --resume to run only what is missing").c_str());
  return report;
}

std::string doppel_executable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

}  // namespace doppel::apps
