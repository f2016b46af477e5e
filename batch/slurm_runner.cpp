#include "batch/slurm_runner.h"

#include <unistd.h>

#include <cctype>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "batch/process.h"
#include "core/error.h"

namespace doppel::batch {
namespace {

namespace fs = std::filesystem;

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// "2,5,7": the array indices of the jobs to run.
std::string index_list(const std::vector<size_t>& jobs) {
  std::string s;
  for (size_t i : jobs) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

// The job id sbatch --parsable prints ("123" or "123;cluster").
std::string submit(const Plan& plan, const Step& step, const std::vector<size_t>& jobs, const SlurmOptions& slurm,
                   const std::string& after) {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=doppel-" + step.name, "--array=" + index_list(jobs),
                                   "--output=" + (plan.state / "logs" / (step.name + "-%a.log")).string(),
                                   "--chdir=" + fs::current_path().string()};
  if (!slurm.partition.empty()) argv.push_back("--partition=" + slurm.partition);
  if (!slurm.time.empty()) argv.push_back("--time=" + slurm.time);
  if (slurm.cpus_per_task > 0) argv.push_back(fmt::format("--cpus-per-task={}", slurm.cpus_per_task));
  if (!after.empty()) {
    argv.push_back("--dependency=afterok:" + after);
    argv.push_back("--kill-on-invalid-dep=yes");
  }
  argv.push_back(script_path(plan, step).string());
  const Finished r = run_captured(argv);
  const std::string id = trimmed(r.out.substr(0, r.out.find(';')));
  if (r.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw UsageError(fmt::format("Slurm refused step {} ({} jobs): sbatch exited with {}: {}", step.name, jobs.size(),
                                 r.status, trimmed(r.err.empty() ? r.out : r.err)));
  return id;
}

struct Queued {
  std::string state, reason;
};

// Array task "JOB_INDEX" -> its state and reason, of this user's jobs that Slurm still lists.
std::map<std::string, Queued> queued_tasks() {
  const Finished r = run_captured({"squeue", "--noheader", "--array", "--user=" + std::to_string(::getuid()),
                                   "--format=%i %T %r"});
  std::map<std::string, Queued> tasks;
  if (r.status != 0) return tasks;  // a slurmctld that does not answer now may later: the next poll asks again
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string id;
    Queued q;
    words >> id >> q.state;
    std::getline(words >> std::ws, q.reason);
    if (!id.empty()) tasks[id] = q;
  }
  return tasks;
}

// Slurm holds a task its node could not start, until an administrator releases it: for the
// batch that is a failure, not a wait without end.
bool launch_failed(const Queued& q) { return q.state == "PENDING" && q.reason == "launch failed requeued held"; }

// JobState and Reason of a task that squeue no longer lists; empty when Slurm has forgotten it.
std::pair<std::string, std::string> finished_state(const std::string& task) {
  const Finished r = run_captured({"scontrol", "--oneliner", "show", "job", task});
  std::string state, reason;
  std::istringstream words(r.out);
  for (std::string word; words >> word;) {
    if (word.rfind("JobState=", 0) == 0) state = word.substr(9);
    if (word.rfind("Reason=", 0) == 0) reason = word.substr(7);
  }
  return {state, reason};
}

}  // namespace

void check_slurm_clients() {
  for (const char* tool : {"sbatch", "squeue", "scontrol", "scancel"})
    if (find_on_path(tool).empty())
      throw UsageError(fmt::format("--slurm: {} is not on the PATH (install Slurm's clients, Debian's slurm-client, or "
                                   "run without --slurm)",
                                   tool));
}

Report run_slurm(const Plan& plan, const RunOptions& options, const SlurmOptions& slurm, const ProgressFn& progress) {
  check_slurm_clients();
  Report report(plan);
  const std::vector<std::vector<size_t>> todo = prepare(plan, options, report);
  std::vector<std::string> ids(plan.steps.size());
  std::string after;
  for (size_t k = 0; k < plan.steps.size(); ++k) {
    if (todo[k].empty()) continue;
    const bool after_another = !after.empty();
    try {
      ids[k] = submit(plan, plan.steps[k], todo[k], slurm, after);
    } catch (const Error&) {
      for (const std::string& id : ids)
        if (!id.empty()) run_captured({"scancel", id});
      throw;
    }
    after = ids[k];
    if (progress)
      progress(fmt::format("step {}: {} job{} submitted as Slurm job {}{}", plan.steps[k].name, todo[k].size(),
                           todo[k].size() == 1 ? "" : "s", ids[k],
                           after_another ? " (after the step before)" : ""));
  }

  std::vector<std::string> submitted;
  for (const std::string& id : ids)
    if (!id.empty()) submitted.push_back(id);
  if (progress && !submitted.empty())
    progress(fmt::format("the tasks run on without this command; `scancel {}` stops them", fmt::join(submitted, " ")));
  Progress shown(plan, progress);
  // A task that squeue no longer lists and that has no exit record yet is given a few polls for
  // the record to appear (a shared filesystem may show it late) before scontrol's state decides.
  std::map<std::pair<size_t, size_t>, int> unlisted_polls;
  constexpr int kGracePolls = 3;
  for (;;) {
    const std::map<std::string, Queued> queued = queued_tasks();
    bool open = false;
    for (size_t k = 0; k < plan.steps.size(); ++k)
      for (size_t i : todo[k]) {
        JobStatus& s = report.steps[k][i];
        if (s.state != JobState::waiting && s.state != JobState::running) continue;
        const Step& step = plan.steps[k];
        const std::string task = fmt::format("{}_{}", ids[k], i);
        if (const std::optional<int> code = read_exit_record(plan, step, i)) {
          s = *code == 0 ? JobStatus{JobState::done, 0, ""} : JobStatus{JobState::failed, *code, "the command failed"};
          continue;
        }
        open = true;
        if (auto it = queued.find(task); it != queued.end()) {
          if (launch_failed(it->second)) {
            run_captured({"scancel", task});
            s = {JobState::failed, 0,
                 "Slurm could not start the task on its node (launch failed requeued held; the node's slurmd log "
                 "says why), so it was cancelled"};
            continue;
          }
          s.state = it->second.state == "PENDING" ? JobState::waiting : JobState::running;
          continue;
        }
        if (++unlisted_polls[{k, i}] < kGracePolls) continue;
        const auto [state, reason] = finished_state(task);
        if (state == "CANCELLED" && reason == "DependencyNeverSatisfied")
          s = {JobState::not_run, 0, "a job of an earlier step failed (Slurm: DependencyNeverSatisfied)"};
        else if (state.empty())
          s = {JobState::failed, 0, "Slurm no longer knows the task and it left no exit record"};
        else if (state == "PENDING" || state == "RUNNING" || state == "CONFIGURING" || state == "COMPLETING")
          continue;  // squeue missed it this time
        else
          s = {JobState::failed, 0, fmt::format("Slurm ended the task: {} ({}) before it wrote its exit record", state, reason)};
      }
    shown.update(report);
    if (!open) break;
    std::this_thread::sleep_for(slurm.poll);
  }
  return report;
}

}  // namespace doppel::batch
