#include "batch/local_runner.h"

#include <chrono>
#include <fstream>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "batch/process.h"
#include "batch/task_script.h"
#include "core/error.h"

namespace doppel::batch {

namespace fs = std::filesystem;

std::vector<std::vector<size_t>> prepare(const Plan& plan, const RunOptions& options, Report& report) {
  std::error_code ec;
  for (const char* sub : {"logs", "exit"}) {
    fs::create_directories(plan.state / sub, ec);
    if (!fs::is_directory(plan.state / sub)) throw OutputError((plan.state / sub).string() + ": cannot create the folder");
  }
  std::vector<std::vector<size_t>> todo(plan.steps.size());
  for (size_t k = 0; k < plan.steps.size(); ++k) {
    const Step& step = plan.steps[k];
    write_task_script(plan, step);
    for (size_t i = 0; i < step.jobs.size(); ++i) {
      if (options.resume && fs::exists(step.jobs[i].output)) {
        report.steps[k][i].state = JobState::complete;
      } else {
        todo[k].push_back(i);
        fs::remove(exit_record_path(plan, step, i), ec);  // an earlier run's: not this one's
      }
    }
  }
  return todo;
}

std::optional<int> read_exit_record(const Plan& plan, const Step& step, size_t job) {
  std::ifstream in(exit_record_path(plan, step, job));
  int code = 0;
  if (in >> code) return code;
  return std::nullopt;
}

Report run_local(const Plan& plan, const RunOptions& options, int jobs, const ProgressFn& progress) {
  if (jobs < 1) throw UsageError(fmt::format("--jobs {}: at least 1", jobs));
  Report report(plan);
  const std::vector<std::vector<size_t>> todo = prepare(plan, options, report);
  Progress shown(plan, progress);
  shown.update(report);
  for (size_t k = 0; k < plan.steps.size(); ++k) {
    const Step& step = plan.steps[k];
    std::vector<JobStatus>& status = report.steps[k];
    if (k > 0 && !report.ok()) {
      for (size_t i : todo[k]) status[i] = {JobState::not_run, 0, "a job of an earlier step failed"};
      shown.update(report);
      continue;
    }
    struct Running {
      size_t job;
      pid_t pid;
    };
    std::vector<Running> running;
    size_t next = 0;
    while (next < todo[k].size() || !running.empty()) {
      while (next < todo[k].size() && static_cast<int>(running.size()) < jobs) {
        const size_t i = todo[k][next++];
        const pid_t pid = spawn_logged({"bash", script_path(plan, step).string()},
                                       {{"SLURM_ARRAY_TASK_ID", std::to_string(i)}}, log_path(plan, step, i));
        running.push_back({i, pid});
        status[i].state = JobState::running;
      }
      shown.update(report);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      for (auto it = running.begin(); it != running.end();) {
        const std::optional<int> code = poll_exit(it->pid);
        if (!code) {
          ++it;
          continue;
        }
        JobStatus& s = status[it->job];
        const std::optional<int> recorded = read_exit_record(plan, step, it->job);
        if (recorded && *recorded == 0)
          s = {JobState::done, 0, ""};
        else if (recorded)
          s = {JobState::failed, *recorded, "the command failed"};
        else
          s = {JobState::failed, *code, fmt::format("the task ended (exit status {}) before writing its exit record", *code)};
        it = running.erase(it);
      }
    }
    shown.update(report);
  }
  return report;
}

}  // namespace doppel::batch
