// A recorded input standing in for a camera that does not end: at the end of the input it is
// opened again and read from the start, at a rate of the caller's choosing. Frame timestamps are
// index / rate, so they keep rising across the restarts.
#pragma once

#include <functional>
#include <memory>

#include "io/source.h"

namespace doppel::io {

class LoopingSource : public Source {
 public:
  using Opener = std::function<std::unique_ptr<Source>()>;
  // Opens the input with `open` (and again at each end). `fps` must be valid. Throws what `open` throws.
  LoopingSource(Opener open, Rational fps);
  const VideoInfo& info() const override { return info_; }
  // Returns false only when the input has no frame at all. Throws InputError if a restart
  // delivers frames of another size.
  bool read(cv::Mat& bgr, FrameMeta& meta) override;
  int64_t restarts() const { return restarts_; }

 private:
  Opener open_;
  std::unique_ptr<Source> source_;
  VideoInfo info_;
  int64_t index_ = 0;
  int64_t restarts_ = 0;
  bool read_since_open_ = false;
};

}  // namespace doppel::io
