#include "io/looping_source.h"

#include <stdexcept>

#include <fmt/format.h>

#include "core/error.h"

namespace doppel::io {

LoopingSource::LoopingSource(Opener open, Rational fps) : open_(std::move(open)), source_(open_()) {
  if (!fps.valid()) throw std::invalid_argument("LoopingSource needs a valid frame rate");
  info_ = source_->info();
  info_.fps = fps;
  info_.frame_count = -1;
  info_.description += ", looped";
}

bool LoopingSource::read(cv::Mat& bgr, FrameMeta& meta) {
  while (!source_->read(bgr, meta)) {
    if (!read_since_open_) return false;
    source_ = open_();
    ++restarts_;
    read_since_open_ = false;
    const VideoInfo& again = source_->info();
    if (again.width != info_.width || again.height != info_.height)
      throw InputError(fmt::format("{}: reopened at {}x{}, was {}x{}", again.description, again.width, again.height,
                                   info_.width, info_.height));
  }
  read_since_open_ = true;
  meta.pts = static_cast<double>(index_++) / info_.fps.value();
  return true;
}

}  // namespace doppel::io
