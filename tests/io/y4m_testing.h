// Helpers of the y4m tests (y4m_header, y4m_stream and y4m_quality): byte streams made and read
// back, test frames, differences.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "io/y4m.h"
#include "io/y4m_sink.h"
#include "io/y4m_source.h"
#include "testing.h"

namespace doppel::io::y4m_testing {

using ::testing::HasSubstr;

using doppel::testing::TempDir;

inline std::vector<uint8_t> bytes(std::string_view s) {
  return {s.begin(), s.end()};
}

inline std::string text(const std::vector<uint8_t>& b) {
  return {b.begin(), b.end()};
}

// A stream of `frames` frames whose planes are all `fill`.
inline std::string stream(const std::string& header, int frames, size_t frame_bytes, char fill = 'P') {
  std::string s = header;
  for (int i = 0; i < frames; ++i) s += "FRAME\n" + std::string(frame_bytes, fill);
  return s;
}

// Keeps the bytes alive for as long as the source reads them.
struct MemorySource {
  explicit MemorySource(std::string s, std::string name = "clip.y4m")
      : data(bytes(s)), source(std::make_unique<MemoryReader>(data, std::move(name))) {}
  std::vector<uint8_t> data;
  Y4mSource source;
};

inline std::string error_of(const std::string& s) {
  try {
    MemorySource m(s);
    cv::Mat bgr;
    FrameMeta meta;
    while (m.source.read(bgr, meta)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline int count_frames(Y4mSource& source) {
  cv::Mat bgr;
  FrameMeta meta;
  int n = 0;
  while (source.read(bgr, meta)) ++n;
  return n;
}

inline std::vector<uint8_t> write_y4m(const std::vector<cv::Mat>& frames, const std::string& chroma,
                               Rational fps = {25, 1}) {
  auto writer = std::make_unique<MemoryWriter>();
  const MemoryWriter& out = *writer;
  Y4mSink sink(std::move(writer), chroma);
  VideoInfo info;
  info.width = frames.empty() ? 0 : frames[0].cols;
  info.height = frames.empty() ? 0 : frames[0].rows;
  info.fps = fps;
  sink.open(info);
  for (const auto& f : frames) sink.write(f);
  sink.close();
  return out.bytes();
}

inline std::vector<cv::Mat> read_y4m(const std::vector<uint8_t>& data) {
  Y4mSource source(std::make_unique<MemoryReader>(data));
  std::vector<cv::Mat> frames;
  cv::Mat bgr;
  FrameMeta meta;
  while (source.read(bgr, meta)) frames.push_back(bgr.clone());
  return frames;
}

inline VideoInfo info_of(int w, int h) {
  VideoInfo info;
  info.width = w;
  info.height = h;
  info.fps = {25, 1};
  return info;
}

inline cv::Mat random_bgr(int w, int h, uint64_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Gradients and slow waves: what 4:2:0 is designed for.
inline cv::Mat smooth_bgr(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(127.5 + 100 * std::sin(2 * CV_PI * x / 160) *
                                                           std::cos(2 * CV_PI * y / 90)),
                    cv::saturate_cast<uint8_t>(20 + 200.0 * x / (w - 1)),
                    cv::saturate_cast<uint8_t>(127.5 + 110 * std::sin(2 * CV_PI * (x + y) / 230)));
    }
  }
  return m;
}

inline cv::Mat real_frame() {
  cv::VideoCapture cap(doppel::testing::shared("data/real/vtest.avi").string());
  cv::Mat frame;
  if (cap.isOpened()) cap.read(frame);
  return frame;
}

struct Diff {
  double max = 0, mean = 0;
};

inline Diff diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return {cv::norm(d, cv::NORM_INF), (m[0] + m[1] + m[2] + m[3]) / d.channels()};
}

inline Diff diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  return diff(cv::Mat(1, static_cast<int>(a.size()), CV_8UC1, const_cast<uint8_t*>(a.data())),
              cv::Mat(1, static_cast<int>(b.size()), CV_8UC1, const_cast<uint8_t*>(b.data())));
}
}  // namespace doppel::io::y4m_testing
