#include "batch/report.h"

#include <algorithm>

#include <fmt/format.h>

namespace doppel::batch {

Report::Report(const Plan& plan) {
  for (const Step& step : plan.steps) steps.emplace_back(step.jobs.size());
}

int Report::count(JobState state) const {
  int n = 0;
  for (const auto& step : steps)
    n += static_cast<int>(std::count_if(step.begin(), step.end(), [&](const JobStatus& s) { return s.state == state; }));
  return n;
}

int Report::exit_code() const {
  for (const auto& step : steps)
    for (const JobStatus& s : step)
      if (s.state == JobState::failed) return s.exit_code ? s.exit_code : 1;
  return ok() ? 0 : 1;
}

std::string Report::counts() const {
  std::string s = fmt::format("{} done, {} running, {} waiting, {} failed", count(JobState::done),
                              count(JobState::running), count(JobState::waiting), count(JobState::failed));
  if (const int n = count(JobState::complete)) s += fmt::format(", {} complete before", n);
  if (const int n = count(JobState::not_run)) s += fmt::format(", {} not run", n);
  return s;
}

std::vector<std::string> Report::problems(const Plan& plan) const {
  std::vector<std::string> lines;
  for (size_t k = 0; k < steps.size(); ++k)
    for (size_t i = 0; i < steps[k].size(); ++i) {
      const JobStatus& s = steps[k][i];
      const Step& step = plan.steps[k];
      if (s.state == JobState::failed)
        lines.push_back(fmt::format("job {} ({}) failed{}: {}; log: {}", step.jobs[i].name, step.name,
                                    s.exit_code ? fmt::format(" with exit code {}", s.exit_code) : "", s.reason,
                                    log_path(plan, step, i).string()));
      else if (s.state == JobState::not_run)
        lines.push_back(fmt::format("job {} ({}) not run: {}", step.jobs[i].name, step.name, s.reason));
    }
  return lines;
}

Progress::Progress(const Plan& plan, ProgressFn print) : plan_(plan), print_(std::move(print)) {}

void Progress::update(const Report& report) {
  if (!print_) return;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  for (const std::string& line : report.problems(plan_))
    if (std::find(reported_.begin(), reported_.end(), line) == reported_.end()) {
      print_(fmt::format("[{:7.1f} s] {}", seconds, line));
      reported_.push_back(line);
    }
  const std::string counts = report.counts();
  if (counts != last_counts_) print_(fmt::format("[{:7.1f} s] {}", seconds, counts));
  last_counts_ = counts;
}

}  // namespace doppel::batch
