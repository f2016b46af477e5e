// Sources, stages and sinks with known behaviour, to test the pipeline without real I/O.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <vector>

#include "core/clock.h"
#include "core/error.h"
#include "core/stage.h"
#include "io/sink.h"
#include "io/source.h"

namespace doppel::testing {

// Frame i is a small image whose first three pixels spell i in base 256.
inline cv::Mat numbered_frame(int64_t i, int w = 32, int h = 24) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  m.at<cv::Vec3b>(0, 0) = cv::Vec3b(i & 0xff, (i >> 8) & 0xff, (i >> 16) & 0xff);
  return m;
}
inline int64_t frame_number(const cv::Mat& m) {
  auto v = m.at<cv::Vec3b>(0, 0);
  return v[0] | (v[1] << 8) | (v[2] << 16);
}

class NumberedSource : public io::Source {
 public:
  NumberedSource(int64_t frames, bool live = false, int width = 32, int height = 24)
      : frames_(frames) {
    info_.width = width;
    info_.height = height;
    info_.fps = {1000, 1};
    info_.live = live;
    info_.description = "numbered";
  }
  const VideoInfo& info() const override { return info_; }
  bool read(cv::Mat& bgr, io::FrameMeta& meta) override {
    if (next_ >= frames_) {
      if (at_end) at_end();
      return false;
    }
    if (before_read) before_read(next_);
    bgr = numbered_frame(next_, info_.width, info_.height);
    if (fail_at == next_) throw InputError("numbered: truncated at frame " + std::to_string(next_));
    if (resize_at == next_) bgr = cv::Mat(10, 10, CV_8UC3, cv::Scalar(0));
    meta.pts = static_cast<double>(next_) / 1000.0;
    meta.capture_ns = now_ns();
    ++next_;
    return true;
  }
  std::function<void(int64_t)> before_read;  // called before frame i is produced
  std::function<void()> at_end;              // called when the end of input is reached
  int64_t fail_at = -1;
  int64_t resize_at = -1;

 private:
  int64_t frames_;
  int64_t next_ = 0;
  VideoInfo info_;
};

class CollectSink : public io::Sink {
 public:
  void open(const VideoInfo& info) override { opened = info; }
  void write(const cv::Mat& bgr) override {
    if (on_write) on_write(frame_number(bgr));
    std::lock_guard lock(mutex);
    numbers.push_back(frame_number(bgr));
  }
  void close() override { ++closes; }

  std::function<void(int64_t)> on_write;
  std::mutex mutex;
  std::vector<int64_t> numbers;
  VideoInfo opened;
  int closes = 0;
};

// Increments a marker pixel so the sink can tell the stage ran; checks packets arrive in order.
class MarkStage : public MapStage {
 public:
  explicit MarkStage(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void process(FramePacket& p) override {
    if (p.index != expected_++) throw std::logic_error(name_ + ": out of order");
    p.image.at<cv::Vec3b>(1, 0)[0] += 1;
  }

 private:
  std::string name_;
  int64_t expected_ = 0;
};

// Emits packet k once packet k+L has arrived, like the Retarget stage with lookahead L.
class LookaheadStage : public Stage {
 public:
  explicit LookaheadStage(size_t lookahead) : lookahead_(lookahead) {}
  std::string name() const override { return "lookahead"; }
  void process(PacketPtr p, const Emit& emit) override {
    held_.push_back(std::move(p));
    max_held = std::max(max_held, held_.size());
    if (held_.size() > lookahead_) {
      emit(std::move(held_.front()));
      held_.erase(held_.begin());
    }
  }
  void flush(const Emit& emit) override {
    for (auto& p : held_) emit(std::move(p));
    held_.clear();
  }
  size_t max_held = 0;

 private:
  size_t lookahead_;
  std::vector<PacketPtr> held_;
};

// A one-shot gate: wait() blocks until open() was called.
class Gate {
 public:
  void open() {
    std::lock_guard lock(m_);
    open_ = true;
    cv_.notify_all();
  }
  void wait() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return open_; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false;
};

}  // namespace doppel::testing
