// A live camera through V4L2: format negotiation, mmap streaming, YUYV/MJPEG decoding to BGR.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <linux/videodev2.h>

#include "core/config.h"
#include "io/source.h"
#include "io/v4l2_device.h"

namespace doppel::io {

// The largest capture width or height asked for or accepted from a driver.
inline constexpr int kV4l2MaxSide = 16384;

struct V4l2SourceSettings {
  enum class Format { automatic, yuyv, mjpeg };

  int width = 1280;
  int height = 720;
  double fps = 30.0;
  Format format = Format::automatic;
  int buffers = 4;
  // A camera that delivers nothing for this long is treated as failed.
  std::chrono::milliseconds frame_timeout{3000};

  // From input.v4l2.{width,height,fps,format,buffers}. Throws UsageError naming the key.
  static V4l2SourceSettings from_config(const Config& config);
  // "auto" | "yuyv" | "mjpeg"; anything else is a UsageError naming input.v4l2.format.
  static Format parse_format(std::string_view text);
};

class V4l2Source : public Source {
 public:
  // Opens the device and starts streaming. Throws DeviceError naming the device when it is
  // missing, inaccessible, busy, not a streaming capture device, or offers no usable format.
  V4l2Source(std::string path, const V4l2SourceSettings& settings,
             std::shared_ptr<V4l2Device> device = system_v4l2_device());
  ~V4l2Source() override;
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;

  const VideoInfo& info() const override { return info_; }
  // Never returns false: a camera has no end. Throws DeviceError when the camera stalls or is
  // unplugged.
  bool read(cv::Mat& bgr, FrameMeta& meta) override;

 private:
  struct Buffer {
    void* data = nullptr;
    size_t length = 0;
  };

  void start(const V4l2SourceSettings& settings);
  void negotiate_format(const V4l2SourceSettings& settings);
  // Whether the driver would deliver `fourcc` at exactly the requested size (VIDIOC_TRY_FMT).
  bool delivers(uint32_t fourcc, const V4l2SourceSettings& settings);
  void negotiate_rate(double fps);
  void start_streaming(int count);
  void release();
  // Waits for a filled buffer and dequeues it into `buf`.
  void dequeue(v4l2_buffer& buf);
  bool decode(const v4l2_buffer& buf, cv::Mat& bgr) const;
  void count_sequence(uint32_t sequence);
  [[noreturn]] void fail_unplugged() const;
  [[noreturn]] void fail_ioctl(const char* what, int err) const;

  std::string path_;
  std::shared_ptr<V4l2Device> device_;
  std::chrono::milliseconds timeout_;
  int fd_ = -1;
  uint32_t pixelformat_ = 0;
  int bytesperline_ = 0;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  VideoInfo info_;

  int64_t delivered_ = 0;
  int64_t first_capture_ns_ = 0;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  int64_t dropped_by_device_ = 0;
  int64_t dropped_corrupt_ = 0;
};

}  // namespace doppel::io
