#include "io/video_file_source.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

extern "C" {
#include <libavutil/log.h>
}

#include "core/clock.h"
#include "core/error.h"
#include "io/input_checks.h"

namespace doppel::io {

Rational rational_fps(double fps) {
  if (!(fps > 0) || !std::isfinite(fps)) return {};
  if (std::abs(fps - std::round(fps)) < 1e-3) return {static_cast<int>(std::round(fps)), 1};
  double ntsc = fps * 1.001;
  if (std::abs(ntsc - std::round(ntsc)) < 1e-3) return {static_cast<int>(std::round(ntsc)) * 1000, 1001};
  return {static_cast<int>(std::round(fps * 1000)), 1000};
}

namespace {
std::string fourcc_text(double v) {
  auto code = static_cast<uint32_t>(v);
  std::string s;
  for (int i = 0; i < 4; ++i) {
    char c = static_cast<char>((code >> (8 * i)) & 0xff);
    if (c > ' ' && c < 127) s += c;
  }
  return s;
}
}  // namespace

void route_ffmpeg_logs() {
  // FFmpeg prints its own diagnostics ("moov atom not found") on stderr; our message already
  // says what is wrong, so show FFmpeg's only when asked for debug output. A user's own
  // OPENCV_FFMPEG_LOGLEVEL wins. OpenCV reads it when its FFmpeg backend first starts.
  const char* level = spdlog::should_log(spdlog::level::debug) ? "32" : "-8";
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", level, 0);
  // The same level for the FFmpeg libraries io/h264_sink calls itself (FFmpeg's numbers: 32 info,
  // -8 quiet).
  av_log_set_level(std::atoi(std::getenv("OPENCV_FFMPEG_LOGLEVEL")));
}

VideoFileSource::VideoFileSource(const std::string& path) : path_(path) {
  check_readable_file(path);
  route_ffmpeg_logs();
  if (!capture_.open(path, cv::CAP_FFMPEG) || !capture_.isOpened()) {
    throw InputError(path + ": not a video that OpenCV/FFmpeg can decode");
  }
  if (!capture_.read(first_) || first_.empty()) {
    throw InputError(path + ": contains no decodable video frame");
  }
  info_.width = first_.cols;
  info_.height = first_.rows;
  info_.fps = rational_fps(capture_.get(cv::CAP_PROP_FPS));
  if (!info_.fps.valid()) {
    spdlog::warn("{}: no frame rate in the file; assuming 25 fps", path);
    info_.fps = {25, 1};
  }
  std::string codec = fourcc_text(capture_.get(cv::CAP_PROP_FOURCC));
  std::string pix = fourcc_text(capture_.get(cv::CAP_PROP_CODEC_PIXEL_FORMAT));
  info_.pixel_format = codec.empty() ? "unknown" : codec;
  if (!pix.empty()) info_.pixel_format += " " + pix;
  double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  info_.frame_count = n > 0 ? static_cast<int64_t>(n) : -1;
  info_.live = false;
  info_.description = "video file " + path;
}

bool VideoFileSource::read(cv::Mat& bgr, FrameMeta& meta) {
  if (!first_.empty()) {
    bgr = std::move(first_);
    first_.release();
  } else {
    // A damaged frame fails the read in the middle of a file, and the reads after it go on: while
    // the container announces more frames, each failed read is a frame lost (counted as corrupt).
    // FFmpeg ends quietly on a cut file; the container's frame count tells us it was cut.
    int64_t lost = 0;
    while (!capture_.read(bgr) || bgr.empty()) {
      if (info_.frame_count <= 0 || index_ + lost >= info_.frame_count - 1) {
        if (info_.frame_count > 0 && index_ < info_.frame_count - 1)
          spdlog::warn("{}: ended at frame {} of the {} the container announces (truncated or damaged?)", path_,
                       index_, info_.frame_count);
        return false;
      }
      ++lost;
    }
    if (lost > 0)
      spdlog::warn("{}: frame{} {}{} could not be decoded (damaged?); skipped", path_, lost > 1 ? "s" : "", index_,
                   lost > 1 ? fmt::format(" to {}", index_ + lost - 1) : "");
    meta.dropped_corrupt = lost;
    index_ += lost;
  }
  if (bgr.channels() != 3) throw InputError(path_ + ": frame " + std::to_string(index_) + " is not colour");
  meta.pts = static_cast<double>(index_) / info_.fps.value();
  meta.capture_ns = now_ns();
  ++index_;
  return true;
}

}  // namespace doppel::io
