// One still image (png, jpg, bmp, tiff, webp, pnm, by the path's extension).
#pragma once

#include <string>

#include "io/sink.h"

namespace doppel::io {

// A one-frame input (a photo, `--frames 1`) writes its frame. An input known to hold more is
// refused before the first frame; one of unknown length that is not live (a pipe) ends with a
// usage error when its second frame arrives, the image holding the first. A live input (a camera)
// keeps its latest frame: a snapshot that follows the stream. Every image is encoded in memory,
// written to a hidden name beside the path and renamed over it, so the path never holds half an
// image.
class ImageSink : public Sink {
 public:
  explicit ImageSink(std::string path);
  void open(const VideoInfo& info) override;
  void write(const cv::Mat& bgr) override;
  void close() override {}

 private:
  std::string path_, partial_, extension_;
  bool live_ = false;
  int64_t written_ = 0;
};

}  // namespace doppel::io
