// `doppel batch`: many `doppel run`s (a library of clips onto targets), locally or as a Slurm
// job array (apps/batch_jobs.h, batch/).
#include <filesystem>

#include "apps/batch_options.h"
#include "apps/commands.h"
#include "batch/job_list.h"
#include "core/error.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;
using batch::RunJob;

// One `doppel run` (the running binary) per job, writing its partial output.
batch::Step run_step(const std::vector<RunJob>& jobs) {
  batch::Step step{"run", {}};
  for (const RunJob& job : jobs) {
    batch::Job j;
    j.name = job.output.filename().string();
    j.output = job.output;
    j.partial = batch::partial_path(job.output);
    j.command = {doppel_executable(), "run", "--input", job.input.string(), "--target", job.target.string(),
                 "--output", j.partial.string()};
    if (!job.config.empty()) j.command.insert(j.command.end(), {"--config", job.config.string()});
    for (const std::string& s : job.sets) j.command.insert(j.command.end(), {"--set", s});
    step.jobs.push_back(std::move(j));
  }
  return step;
}

struct BatchCommandOptions {
  std::string job_list;
  std::string inputs, target, out_dir, extension = "mp4", config;
  std::vector<std::string> sets;
  BatchOptions run;
};

void batch_command(const BatchCommandOptions& o) {
  if (o.job_list.empty() == o.inputs.empty())
    throw UsageError("give a job list (JOBS.toml) or --inputs GLOB --target T --out-dir D, not both");
  if (!o.inputs.empty() && (o.target.empty() || o.out_dir.empty()))
    throw UsageError("--inputs needs --target and --out-dir");
  if (!o.job_list.empty() && (!o.target.empty() || !o.out_dir.empty() || !o.config.empty() || !o.sets.empty()))
    throw UsageError("--target, --out-dir, --config and --set go with --inputs; a job list sets them per job");
  o.run.check();
  const std::vector<RunJob> jobs = o.job_list.empty()
                                       ? batch::glob_jobs(o.inputs, o.target, o.out_dir, o.extension, o.config, o.sets)
                                       : batch::read_job_list(o.job_list);
  batch::check_jobs(jobs);
  batch::Plan plan;
  if (!o.run.state.empty())
    plan.state = fs::absolute(o.run.state);
  else if (!o.job_list.empty())
    plan.state = fs::absolute(fs::path(o.job_list).replace_extension(".batch"));
  else
    plan.state = fs::absolute(o.out_dir) / ".doppel-batch";
  plan.steps.push_back(run_step(jobs));
  const batch::Report report = o.run.run(plan, "batch");
  if (!report.ok()) throw Exit{report.exit_code()};
}

}  // namespace

void add_batch_command(CLI::App& root) {
  auto opts = std::make_shared<BatchCommandOptions>();
  auto* cmd = root.add_subcommand("batch", "Many `doppel run`s: a library of clips onto targets, locally or on Slurm");
  cmd->add_option("joblist", opts->job_list, "Job list (TOML, see below)")->type_name("JOBS.toml");
  cmd->add_option("--inputs", opts->inputs, "Instead of a job list: every file this glob matches (quote it), ...");
  cmd->add_option("--target", opts->target, "... each onto this target (NAME.doppel) ...");
  cmd->add_option("--out-dir", opts->out_dir, "... written to OUT_DIR/STEM.EXT");
  cmd->add_option("--ext", opts->extension, "With --inputs: the outputs' extension (their format)")->capture_default_str();
  cmd->add_option("--config", opts->config, "With --inputs: every run's --config");
  cmd->add_option("--set", opts->sets, "With --inputs: every run's --set (repeatable)")->type_name("KEY=VALUE");
  opts->run.add_to(*cmd, true);
  cmd->footer(
      "Each job is one `doppel run --input I --target T --output O` (and its --config and --sets). Before\n"
      "anything runs, every input, target and config file is checked, every job's configuration is\n"
      "loaded, and no two jobs may write one output: a mistake is an error naming the job.\n"
      "\n"
      "A job list (paths relative to its folder):\n"
      "  config = \"live.toml\"             # optional: every job's --config\n"
      "  set = [\"render.layout=output\"]   # optional: every job's --set, before a job's own\n"
      "  [[job]]\n"
      "  input = \"clips/a.mp4\"\n"
      "  target = \"targets/anna.doppel\"\n"
      "  output = \"out/a.mp4\"\n"
      "  config = \"quality.toml\"          # optional: replaces the list's\n"
      "  set = [\"fit.stature=1.72\"]       # optional: after the list's\n"
      "\n"
      "Every job writes its output under a hidden name (out/.a.partial.mp4) and renames it when the run\n"
      "succeeded: an output under its own name is complete, and a job killed half way (by the\n"
      "scheduler, a time limit, Ctrl-C) leaves none. --resume runs only the jobs whose output is missing.\n"
      "One job failing does not stop the others; the summary lists each failure with its log.\n"
      "\n"
      "Locally (the default) up to --jobs runs at once (1 suits 2 cores: a run already uses both).\n"
      "With --slurm, one `sbatch --array` with a generated script (STATE/run.sh), one task per job, then\n"
      "this command follows the tasks (squeue, scontrol and each task's exit record) until all have\n"
      "ended. On a cluster the doppel binary, its models (build/release/models), the targets, the inputs,\n"
      "the outputs' folders and the state folder must be on a filesystem every node sees.\n"
      "The state folder (--state) holds STATE/run.sh, STATE/logs/run-N.log and STATE/exit/run-N;\n"
      "default: JOBS.batch beside the job list, or OUT_DIR/.doppel-batch.\n"
      "\n"
      "Exit status: 0 when every job succeeded, else the first failed job's exit code (1 when the\n"
      "scheduler killed it); 2 for a bad job list or flags, 3 for a missing input or target.");
  cmd->callback([opts] { batch_command(*opts); });
}

}  // namespace doppel::apps
