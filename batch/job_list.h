// The jobs of `doppel batch`, each one run of an input with a target into an output: from a job
// list (TOML) or a glob of inputs, checked before anything runs.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace doppel::batch {

struct RunJob {
  std::filesystem::path input, target, output;  // absolute
  std::filesystem::path config;                 // --config; empty: none
  std::vector<std::string> sets;                // --set KEY=VALUE, in order
  std::string where;                            // "jobs.toml, job 3": for messages
};

// A job list:
//   config = "live.toml"              # optional, every job's --config
//   set = ["render.layout=output"]    # optional, every job's --set (before a job's own)
//   [[job]]
//   input = "clips/a.mp4"
//   target = "targets/anna.doppel"
//   output = "out/a.mp4"
//   config = "..."                    # optional: replaces the list's
//   set = ["..."]                     # optional: after the list's
// Relative paths are the list's folder's. Throws InputError naming the file, the job and the key.
std::vector<RunJob> read_job_list(const std::filesystem::path& file);
// The same on the list's text; `file` names it in messages and is the base of relative paths.
std::vector<RunJob> parse_job_list(std::string_view text, const std::filesystem::path& file);

// One job per file `pattern` matches (sorted), each written to OUT_DIR/STEM.EXT.
std::vector<RunJob> glob_jobs(const std::string& pattern, const std::filesystem::path& target,
                              const std::filesystem::path& out_dir, const std::string& extension,
                              const std::filesystem::path& config, const std::vector<std::string>& sets);

// Before anything runs: every input, target and config file there, every job's configuration
// valid (its keys and values), no two jobs writing one output and no output an input; the
// outputs' folders are created. Throws InputError / UsageError / OutputError naming the job.
void check_jobs(const std::vector<RunJob>& jobs);

}  // namespace doppel::batch
