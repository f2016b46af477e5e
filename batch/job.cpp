#include "batch/job.h"

#include <fmt/format.h>

namespace doppel::batch {

std::filesystem::path partial_path(const std::filesystem::path& output) {
  return output.parent_path() / ("." + output.stem().string() + ".partial" + output.extension().string());
}

std::filesystem::path script_path(const Plan& plan, const Step& step) { return plan.state / (step.name + ".sh"); }

std::filesystem::path log_path(const Plan& plan, const Step& step, size_t job) {
  return plan.state / "logs" / fmt::format("{}-{}.log", step.name, job);
}

std::filesystem::path exit_record_path(const Plan& plan, const Step& step, size_t job) {
  return plan.state / "exit" / fmt::format("{}-{}", step.name, job);
}

}  // namespace doppel::batch
