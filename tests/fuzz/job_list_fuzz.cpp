// A `doppel batch` job list on arbitrary bytes: parse_job_list either refuses it (InputError
// naming the list) or gives jobs that keep its promises: every job has an input, a target and an
// output, all absolute, and every --set is a key=value.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "batch/job_list.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doppel;
  std::vector<batch::RunJob> jobs;
  try {
    jobs = batch::parse_job_list(std::string_view(reinterpret_cast<const char*>(data), size), "/fuzz/jobs.toml");
  } catch (const InputError&) {
    return 0;
  }
  if (jobs.empty()) std::abort();
  for (const batch::RunJob& job : jobs) {
    if (!job.input.is_absolute() || !job.target.is_absolute() || !job.output.is_absolute()) std::abort();
    if (!job.config.empty() && !job.config.is_absolute()) std::abort();
    for (const std::string& s : job.sets)
      if (s.find('=') == std::string::npos) std::abort();
  }
  return 0;
}
