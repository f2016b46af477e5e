// Helpers of the V4L2 tests (v4l2_source, v4l2_sink and v4l2_device): the fake camera and
// loopback output, capture settings, error messages and the bounds decoded frames must meet.
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include "core/clock.h"
#include "core/config.h"
#include "core/error.h"
#include "io/v4l2_sink.h"
#include "io/v4l2_source.h"
#include "tests/io/fake_v4l2_device.h"

namespace v4l2_testing {


using doppel::Config;
using doppel::DeviceError;
using doppel::OutputError;
using doppel::UsageError;
using doppel::VideoInfo;
using doppel::io::FrameMeta;
using doppel::io::V4l2Sink;
using doppel::io::V4l2Source;
using doppel::io::V4l2SourceSettings;
using doppel::testing::FakeV4l2Device;
using doppel::testing::test_pattern;
using Format = V4l2SourceSettings::Format;
using ::testing::HasSubstr;

// Bounds on |decoded - pattern| per 8-bit channel, for the smooth test pattern (measured here:
// YUYV max 3 / mean 0.57, MJPEG max 4 / mean 0.58, I420 max 6 / mean 0.97).
// YUYV: rounding Y/Cb/Cr to integers (one Y step is 255/219 ≈ 1.2 levels, one chroma step up to
// ≈ 2 levels of B or R) plus chroma averaged over 2 pixels of a pattern that changes ≤ 3 levels
// per pixel.
constexpr double kYuyvMax = 4;
constexpr double kYuyvMean = 1.0;
// MJPEG at quality 95: quantisation noise on top of 4:2:0 chroma (half resolution both ways).
constexpr double kJpegMax = 8;
constexpr double kJpegMean = 1.0;
// The sink's I420 output also halves chroma resolution vertically.
constexpr double kI420Max = 8;
constexpr double kI420Mean = 1.5;

struct Diff {
  double max = 0;
  double mean = 0;
};

inline Diff diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  Diff r;
  cv::minMaxLoc(d.reshape(1), nullptr, &r.max);
  cv::Scalar m = cv::mean(d);
  r.mean = (m[0] + m[1] + m[2]) / 3;
  return r;
}

inline std::shared_ptr<FakeV4l2Device> camera(std::vector<uint32_t> formats = {V4L2_PIX_FMT_YUYV,
                                                                               V4L2_PIX_FMT_MJPEG}) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->formats = std::move(formats);
  return dev;
}

inline V4l2SourceSettings settings(Format format = Format::automatic) {
  V4l2SourceSettings s;
  s.width = 320;
  s.height = 240;
  s.fps = 30;
  s.format = format;
  s.buffers = 4;
  return s;
}

// The message of the DeviceError `f` throws, or a note that it threw none.
inline std::string device_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const DeviceError& e) {
    return e.what();
  }
  return "(no DeviceError)";
}

// The message of the UsageError `f` throws.
inline std::string usage_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(no UsageError)";
}

struct Frame {
  cv::Mat bgr;
  FrameMeta meta;
};

inline std::vector<Frame> read_frames(V4l2Source& source, int n) {
  std::vector<Frame> frames(static_cast<size_t>(n));
  for (auto& f : frames) EXPECT_TRUE(source.read(f.bgr, f.meta));
  return frames;
}

// An output device as v4l2loopback presents one.
inline std::shared_ptr<FakeV4l2Device> loopback() {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->path = "/dev/video1";
  dev->card = "Dummy video device (0x0000)";
  dev->capabilities = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_READWRITE | V4L2_CAP_STREAMING;
  return dev;
}

inline VideoInfo output_info(int width = 320, int height = 240) {
  VideoInfo info;
  info.width = width;
  info.height = height;
  info.fps = {30, 1};
  return info;
}

}  // namespace v4l2_testing
