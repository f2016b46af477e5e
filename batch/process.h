// Child processes of a batch: the Slurm clients (their output read back) and local tasks (their
// output to a log file).
#pragma once

#include <sys/types.h>

#include <optional>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace doppel::batch {

// The program's path as the shell would find it on $PATH; empty when it is not there.
std::string find_on_path(const std::string& program);

struct Finished {
  int status = -1;  // the exit code; 128 + the signal that ended it
  std::string out, err;
};

// Runs argv to its end with stdout and stderr captured. Throws doppel::Error when it cannot start.
Finished run_captured(const std::vector<std::string>& argv);

// Starts argv with `env` added to this process's environment, stdout and stderr to `log`
// (truncated). Throws doppel::Error when it cannot start.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::vector<std::pair<std::string, std::string>>& env,
                   const std::filesystem::path& log);

// The child's exit status (as run_captured's) once it has ended, without waiting.
std::optional<int> poll_exit(pid_t child);

}  // namespace doppel::batch
