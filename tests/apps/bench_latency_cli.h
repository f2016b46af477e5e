// The `doppel bench-latency` tests' inputs, written once per program.
#pragma once

#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli.h"
#include "synthetic_target_file.h"

namespace doppel::testing {

// Written once: a synthetic target (no views) and six frames of the dance clip at 320×180, which a
// run at 10 fps for one second plays one and a half times (the input loops).
class BenchLatencyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    write_synthetic_target(target(), 128);
    std::filesystem::create_directories(frames());
    cv::VideoCapture clip(shared("data/real/dance_1080p30.mp4").string());
    cv::Mat frame, small;
    for (int i = 0; i < 6 && clip.read(frame); ++i) {
      cv::resize(frame, small, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
      cv::imwrite((frames() / fmt::format("{:03d}.png", i)).string(), small);
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path target() { return *dir_ / "alice.doppel"; }
  static std::filesystem::path frames() { return *dir_ / "frames"; }
  static std::string bench(const std::string& flags) {
    return "$DOPPEL bench-latency -i " + quote(frames().string()) + " --target " + quote(target().string()) + " " +
           flags;
  }
  static inline TempDir* dir_ = nullptr;
};

}  // namespace doppel::testing
