#include "io/simple_sinks.h"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "io/input_checks.h"
#include "io/video_file_source.h"

namespace doppel::io {

namespace fs = std::filesystem;

void RawSink::write(const cv::Mat& bgr) {
  if (bgr.isContinuous()) {
    out_->write(bgr.data, bgr.total() * bgr.elemSize());
  } else {
    for (int r = 0; r < bgr.rows; ++r) out_->write(bgr.ptr(r), static_cast<size_t>(bgr.cols) * bgr.elemSize());
  }
}

std::string ffmpeg_command_for_raw(const VideoInfo& info, const std::string& out) {
  return fmt::format("ffmpeg -f rawvideo -pix_fmt bgr24 -video_size {}x{} -framerate {}/{} -i - {}",
                     info.width, info.height, info.fps.num, info.fps.den, out);
}

VideoFileSink::VideoFileSink(std::string path, std::string fourcc)
    : path_(std::move(path)), fourcc_(std::move(fourcc)) {
  if (fourcc_ != "auto" && fourcc_.size() != 4) {
    throw UsageError("config 'output.fourcc' = \"" + fourcc_ + "\" must be \"auto\" or four characters");
  }
}

void VideoFileSink::open(const VideoInfo& info) {
  check_writable_path(path_);
  route_ffmpeg_logs();
  const std::string ext = lower_extension(path_);
  std::vector<std::string> candidates;
  if (fourcc_ != "auto") {
    candidates = {fourcc_};
  } else if (ext == ".avi") {
    candidates = {"MJPG"};
  } else {
    candidates = {"mp4v", "MJPG"};
  }
  double fps = info.fps.valid() ? info.fps.value() : 25.0;
  for (const auto& c : candidates) {
    int code = cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]);
    if (writer_.open(path_, cv::CAP_FFMPEG, code, fps, cv::Size(info.width, info.height), true)) {
      codec_ = c;
      spdlog::debug("{}: writing with codec {}", path_, c);
      return;
    }
  }
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c;
  throw OutputError(path_ + ": OpenCV/FFmpeg cannot write this container with codec " + tried);
}

void VideoFileSink::write(const cv::Mat& bgr) {
  writer_.write(bgr);
  ++written_;
}

void VideoFileSink::close() {
  if (!writer_.isOpened()) return;
  writer_.release();
  std::error_code ec;
  if (written_ > 0 && (!fs::exists(path_, ec) || fs::file_size(path_, ec) == 0)) {
    throw OutputError(path_ + ": the encoder wrote nothing (disk full?)");
  }
}

}  // namespace doppel::io
