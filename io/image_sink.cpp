#include "io/image_sink.h"

#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/byte_stream.h"
#include "io/input_checks.h"

namespace doppel::io {

namespace fs = std::filesystem;

namespace {

// What the user may have meant instead of one image, spelled with their own path.
std::string alternatives(const fs::path& path, const std::string& extension) {
  const fs::path stem = path.parent_path() / path.stem();
  return fmt::format("write an image sequence ({}/%06d{}) or a video ({}.mp4), or take one frame (--frames 1)",
                     stem.string(), extension, stem.string());
}

}  // namespace

ImageSink::ImageSink(std::string path) : path_(std::move(path)), extension_(lower_extension(path_)) {
  const fs::path p(path_);
  partial_ = (p.parent_path() / ("." + p.filename().string() + ".partial")).string();
}

void ImageSink::open(const VideoInfo& info) {
  check_writable_path(path_);
  if (!cv::haveImageWriter(path_)) {
    throw OutputError(path_ + ": OpenCV has no encoder for " + extension_ + " images");
  }
  if (info.frame_count > 1) {
    throw UsageError(fmt::format("{}: an image holds one frame and the input has {}: {}", path_, info.frame_count,
                                 alternatives(path_, extension_)));
  }
  live_ = info.live;
}

void ImageSink::write(const cv::Mat& bgr) {
  if (written_ > 0 && !live_) {
    throw UsageError(fmt::format("{}: an image holds one frame and the input has more (frame {} arrived; the "
                                 "image holds frame 0): {}",
                                 path_, written_, alternatives(path_, extension_)));
  }
  std::vector<uint8_t> bytes;
  try {
    if (!cv::imencode(extension_, bgr, bytes)) throw OutputError(path_ + ": cannot encode the frame");
  } catch (const cv::Exception& e) {
    throw OutputError(path_ + ": cannot encode the frame: " + e.what());
  }
  try {
    auto out = FdWriter::open(partial_);
    out->write(bytes.data(), bytes.size());
    out->flush();
  } catch (const Error& e) {
    std::error_code ec;
    fs::remove(partial_, ec);
    throw OutputError(fmt::format("{}: cannot write the image: {}", path_, e.what()));
  }
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) {
    fs::remove(partial_, ec);
    throw OutputError(path_ + ": cannot replace the image: " + ec.message());
  }
  ++written_;
}

}  // namespace doppel::io
