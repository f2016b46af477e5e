#include "io/image_sequence.h"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <regex>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "io/input_checks.h"
#include "io/video_file_source.h"

namespace doppel::io {

namespace fs = std::filesystem;

namespace {

// A printf frame-number conversion: %d, %5d, %05d (widths up to 99: a wider one is no pattern).
const std::regex& printf_number() {
  static const std::regex re("%0?[0-9]{0,2}d");
  return re;
}

bool has_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

std::string format_frame(const std::string& pattern, int64_t i) {
  std::smatch m;
  std::regex_search(pattern, m, printf_number());
  std::string spec = m.str();  // e.g. %05d
  std::string width = spec.substr(1, spec.size() - 2);
  std::string number = fmt::format("{}", i);
  size_t w = width.empty() ? 0 : static_cast<size_t>(std::stoi(width));
  if (number.size() < w) number.insert(0, w - number.size(), width[0] == '0' ? '0' : ' ');
  return m.prefix().str() + number + m.suffix().str();
}

std::vector<std::string> list_files(const std::string& spec) {
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_directory(spec, ec)) {
    for (const auto& e : fs::directory_iterator(spec, ec)) {
      if (e.is_regular_file(ec) && has_image_extension(e.path().string())) files.push_back(e.path().string());
    }
  } else if (std::regex_search(spec, printf_number())) {
    // Like FFmpeg's image2 demuxer: the first number may be anywhere in 0..4; stop at a gap.
    // A name too long for the file system (a wide pattern) exists as little as a missing one.
    auto exists = [&](int64_t i) { return fs::exists(format_frame(spec, i), ec); };
    int64_t first = 0;
    while (first < 5 && !exists(first)) ++first;
    for (int64_t i = first; first < 5 && exists(i); ++i) {
      files.push_back(format_frame(spec, i));
    }
    return files;  // already in frame order
  } else if (has_glob(spec)) {
    glob_t g{};
    if (::glob(spec.c_str(), 0, nullptr, &g) == 0) {
      for (size_t i = 0; i < g.gl_pathc; ++i) {
        if (fs::is_regular_file(g.gl_pathv[i], ec)) files.emplace_back(g.gl_pathv[i]);
      }
    }
    globfree(&g);
  } else {
    check_readable_file(spec);
    files.push_back(spec);
  }
  std::sort(files.begin(), files.end(), natural_less);
  return files;
}

}  // namespace

bool is_sequence_pattern(const std::string& spec) {
  std::error_code ec;
  return fs::is_directory(spec, ec) || has_glob(spec) || std::regex_search(spec, printf_number());
}

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      // Compare as numbers without overflow: strip leading zeros, then length, then digits.
      auto strip = [](const std::string& s, size_t from, size_t to) {
        while (from + 1 < to && s[from] == '0') ++from;
        return s.substr(from, to - from);
      };
      std::string x = strip(a, i, i2), y = strip(b, j, j2);
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      if (i2 - i != j2 - j) return i2 - i < j2 - j;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool has_image_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  static const char* known[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff",
                                ".webp", ".pgm", ".ppm", ".pnm", ".jp2"};
  return std::any_of(std::begin(known), std::end(known), [&](const char* k) { return ext == k; });
}

ImageSequenceSource::ImageSequenceSource(const std::string& spec, double fps)
    : files_(list_files(spec)) {
  if (files_.empty()) throw InputError(spec + ": no image files match");
  first_ = cv::imread(files_[0], cv::IMREAD_COLOR);
  if (first_.empty()) throw InputError(files_[0] + ": frame 0: not an image OpenCV can decode");
  info_.width = first_.cols;
  info_.height = first_.rows;
  info_.fps = rational_fps(fps);
  info_.pixel_format = "bgr24 (" + fs::path(files_[0]).extension().string().substr(1) + ")";
  info_.frame_count = static_cast<int64_t>(files_.size());
  info_.description = fmt::format("image sequence {} ({} files)", spec, files_.size());
}

bool ImageSequenceSource::read(cv::Mat& bgr, FrameMeta& meta) {
  if (next_ >= files_.size()) return false;
  if (next_ == 0) {
    bgr = std::move(first_);
    first_.release();
  } else {
    bgr = cv::imread(files_[next_], cv::IMREAD_COLOR);
    if (bgr.empty()) {
      throw InputError(files_[next_] + ": frame " + std::to_string(next_) +
                       ": not an image OpenCV can decode");
    }
  }
  meta.pts = static_cast<double>(next_) / info_.fps.value();
  meta.capture_ns = now_ns();
  ++next_;
  return true;
}

PngSequenceSink::PngSequenceSink(const std::string& spec) : spec_(spec) {
  if (std::regex_search(spec, printf_number())) {
    pattern_ = spec;
  } else {
    pattern_ = (fs::path(spec) / "%06d.png").string();
  }
}

std::string PngSequenceSink::path_for(int64_t index) const { return format_frame(pattern_, index); }

void PngSequenceSink::open(const VideoInfo&) {
  fs::path dir = fs::path(pattern_).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec) || !fs::create_directory(dir, ec)) {
      throw OutputError(spec_ + ": cannot create folder " + dir.string());
    }
  }
  check_writable_path(path_for(0));
}

void PngSequenceSink::write(const cv::Mat& bgr) {
  std::string path = path_for(index_);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw OutputError(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw OutputError(path + ": cannot write PNG");
  ++index_;
}

}  // namespace doppel::io
