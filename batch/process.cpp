#include "batch/process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

extern char** environ;

namespace doppel::batch {
namespace {

namespace fs = std::filesystem;

int status_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> c;
  for (std::string& s : strings) c.push_back(s.data());
  c.push_back(nullptr);
  return c;
}

// posix_spawnp with stdout and stderr opened on the given files (stdin from /dev/null).
pid_t spawn(const std::vector<std::string>& argv, std::vector<std::string> env, const fs::path& out, const fs::path& err) {
  if (argv.empty()) throw std::logic_error("spawn: an empty command");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err == out)
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  else
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args = argv;
  std::vector<char*> c_args = c_strings(args), c_env = c_strings(env);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0].c_str(), &actions, nullptr, c_args.data(), c_env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error(ExitCode::failure, argv[0] + ": cannot be started: " + std::strerror(rc));
  return pid;
}

std::vector<std::string> environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  return env;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(ExitCode::failure, std::string("waitpid: ") + std::strerror(errno));
  return status_code(status);
}

}  // namespace

std::string find_on_path(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0 ? program : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate.string();
  }
  return {};
}

Finished run_captured(const std::vector<std::string>& argv) {
  char dir_template[] = "/tmp/doppel-batch-XXXXXX";
  if (!::mkdtemp(dir_template)) throw Error(ExitCode::output, std::string("/tmp: cannot create a folder: ") + std::strerror(errno));
  const fs::path dir = dir_template, out = dir / "out", err = dir / "err";
  Finished f;
  try {
    f.status = wait_for(spawn(argv, environment(), out, err));
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
  f.out = slurp(out);
  f.err = slurp(err);
  fs::remove_all(dir);
  return f;
}

pid_t spawn_logged(const std::vector<std::string>& argv, const std::vector<std::pair<std::string, std::string>>& env,
                   const fs::path& log) {
  std::vector<std::string> full;
  for (std::string& e : environment()) {
    const auto set_here = [&](const auto& kv) { return e.rfind(kv.first + "=", 0) == 0; };
    if (std::none_of(env.begin(), env.end(), set_here)) full.push_back(std::move(e));
  }
  for (const auto& [key, value] : env) full.push_back(key + "=" + value);
  return spawn(argv, full, log, log);
}

std::optional<int> poll_exit(pid_t child) {
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(child, &status, WNOHANG)) < 0)
    if (errno != EINTR) throw Error(ExitCode::failure, std::string("waitpid: ") + std::strerror(errno));
  if (r == 0) return std::nullopt;
  return status_code(status);
}

}  // namespace doppel::batch
