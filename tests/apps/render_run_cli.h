// One synthetic target for the `doppel run --target` tests, written once per program
// (synthetic_target_file.h).
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli.h"
#include "synthetic_target_file.h"

namespace doppel::testing {

class RenderRunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    write_synthetic_target(target(), 256);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path target() { return *dir_ / "alice.doppel"; }
  static inline TempDir* dir_ = nullptr;
};

inline std::string dance() { return quote(shared("data/real/dance_1080p30.mp4").string()); }

}  // namespace doppel::testing
