// H.264 video files (.mp4, .mkv, .mov, .m4v) written through FFmpeg's own libraries: libx264 at
// a preset the user picks, frame threads bounded. OpenCV's writer gives libx264 its slow default
// preset and no way to change it: the 3840×1080 side-by-side demo spent 46 % of the run's CPU and
// 1.7 GB of memory in the encoder.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "io/sink.h"

namespace doppel::io {

struct H264Options {
  std::string preset = "superfast";  // libx264's speed/size dial: ultrafast … placebo
  // libx264's tune, "" for none. zerolatency: no B-frames and no lookahead, so the encoder holds
  // no frames (the 3840×1080 demo: 194 MB less memory, the file 6 % larger at the same quality).
  std::string tune = "zerolatency";
  int crf = 23;                     // constant quality, 0 (lossless) … 51
  int threads = 2;                  // the encoder's threads (each holds frames: memory)
};

// Whether `path` names a container written as H.264 when output.fourcc is "auto": .mp4, .mkv,
// .mov, .m4v (any case).
bool is_h264_container(const std::string& path);

class H264FileSink : public Sink {
 public:
  // Throws UsageError for a preset or tune libx264 does not know (checked at open) or a crf
  // outside 0–51.
  H264FileSink(std::string path, H264Options options);
  ~H264FileSink() override;
  H264FileSink(const H264FileSink&) = delete;
  H264FileSink& operator=(const H264FileSink&) = delete;

  // 4:2:0 chroma for even frame sizes (what players expect); an odd size, which 4:2:0 cannot
  // hold, is written 4:4:4. Throws OutputError naming the path when FFmpeg cannot write there.
  void open(const VideoInfo& info) override;
  void write(const cv::Mat& bgr) override;
  // Drains the encoder and writes the trailer; a file left without its trailer is not playable.
  void close() override;

 private:
  struct Impl;
  std::string path_;
  H264Options options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doppel::io
