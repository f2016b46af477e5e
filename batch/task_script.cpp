#include "batch/task_script.h"

#include <fstream>

#include <fmt/format.h>

#include "core/error.h"

namespace doppel::batch {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_task_script(const Plan& plan, const Step& step) {
  std::string jobs;
  for (size_t i = 0; i < step.jobs.size(); ++i) {
    const Job& job = step.jobs[i];
    std::string command;
    for (const std::string& arg : job.command) command += " " + shell_quote(arg);
    jobs += fmt::format("  {}) name={}; out={}; part={}; record={}; cmd=({});;\n", i, shell_quote(job.name),
                        shell_quote(job.output.string()), shell_quote(job.partial.string()),
                        shell_quote(exit_record_path(plan, step, i).string()), command.substr(1));
  }
  const fs::path path = script_path(plan, step);
  std::ofstream out(path);
  // The exit record is written to a temporary name and renamed, so a reader never sees half of it.
  out << fmt::format(R"SH(#!/bin/bash
# doppel batch, step {step}: {n} jobs, one per task of a job array. Slurm gives the task its
# SLURM_ARRAY_TASK_ID; `doppel batch` without --slurm sets it the same way for a local run.
set -u
task="${{SLURM_ARRAY_TASK_ID:?this script runs as a task of a job array}}"
case "$task" in
{jobs}  *) echo "doppel batch: step {step} has no job $task" >&2; exit 2;;
esac
rm -f -- "$record" "$record.tmp"
rm -rf -- "$part"
echo "doppel batch: job $task ($name) on $(hostname) at $(date -Is)" >&2
"${{cmd[@]}}"
rc=$?
if (( rc == 0 )); then
  if [[ ! -e $part ]]; then
    echo "doppel batch: job $task ($name): the command succeeded but wrote no $part" >&2
    rc=4
  else
    if [[ -d $part ]]; then rm -rf -- "$out"; fi
    mv -f -T -- "$part" "$out" || rc=4
  fi
fi
# A failed attempt's output is half written: it goes.
if (( rc != 0 )); then rm -rf -- "$part"; fi
echo "doppel batch: job $task ($name) ended with exit code $rc at $(date -Is)" >&2
printf '%d\n' "$rc" > "$record.tmp" && mv -f -- "$record.tmp" "$record"
exit "$rc"
)SH",
                     fmt::arg("step", step.name), fmt::arg("n", step.jobs.size()), fmt::arg("jobs", jobs));
  out.close();
  if (!out) throw OutputError(path.string() + ": cannot be written");
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

}  // namespace doppel::batch
