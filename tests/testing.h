// Shared helpers for doppel's tests: where the shared data is, scratch folders, running the CLI.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace doppel::testing {

// The build's paths (testing_paths.cpp): the shared folder it was configured with, the checkout,
// and the doppel binary.
std::filesystem::path shared_default_dir();
std::filesystem::path source_dir();
std::filesystem::path cli_path();

// ../shared, or $DOPPEL_SHARED.
inline std::filesystem::path shared_dir() {
  const char* env = std::getenv("DOPPEL_SHARED");
  return env && *env ? std::filesystem::path(env) : shared_default_dir();
}

inline std::filesystem::path shared(const std::string& relative) {
  return shared_dir() / relative;
}

// A fresh, empty folder for one test, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "doppel";
    path_ = std::filesystem::temp_directory_path() /
            ("doppel-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& leaf) const { return path_ / leaf; }

 private:
  std::filesystem::path path_;
};

}  // namespace doppel::testing
