// Video files through OpenCV's FFmpeg backend (mp4, avi, mkv, …).
#pragma once

#include <string>

#include <opencv2/videoio.hpp>

#include "io/source.h"

namespace doppel::io {

class VideoFileSource : public Source {
 public:
  // Throws InputError naming the path if it is missing, unreadable, empty or not a video.
  explicit VideoFileSource(const std::string& path);
  const VideoInfo& info() const override { return info_; }
  bool read(cv::Mat& bgr, FrameMeta& meta) override;

 private:
  std::string path_;
  cv::VideoCapture capture_;
  VideoInfo info_;
  cv::Mat first_;  // decoded at open to prove the file is a video; handed out first
  int64_t index_ = 0;
};

// Keeps FFmpeg's own log lines off stderr unless debug logging is on (OPENCV_FFMPEG_LOGLEVEL,
// if the user set it, wins), for OpenCV's FFmpeg backend and for the FFmpeg libraries doppel calls.
void route_ffmpeg_logs();

// The exact rate for the common broadcast rates (30000/1001, …), else a millesimal fraction.
Rational rational_fps(double fps);

}  // namespace doppel::io
