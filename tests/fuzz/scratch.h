// A fuzz target's scratch file or folder in the temporary directory: one per process (named with
// its pid, so targets running side by side do not share one), removed when the process exits.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include <fmt/format.h>

namespace doppel::fuzz {

class Scratch {
 public:
  // doppel_NAME_PID.EXTENSION (extension with its dot, or empty)
  explicit Scratch(const std::string& name, const std::string& extension = "")
      : path_(std::filesystem::temp_directory_path() / fmt::format("doppel_{}_{}{}", name, ::getpid(), extension)) {}
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace doppel::fuzz
