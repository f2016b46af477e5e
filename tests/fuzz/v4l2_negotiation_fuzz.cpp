// The V4L2 source against a driver that answers anything: the fake camera of the io tests, set
// up from the first bytes (formats, sizes, rates, buffers, padding), then while bytes last any
// ioctl answer may be rewritten (sizes, strides, formats, buffer counts and lengths, sequence
// numbers, flags) or its result turned into an error. The source must either throw a
// DeviceError naming the device or deliver frames of the size it reports, and release every
// descriptor and mapping either way.
#include <linux/videodev2.h>

#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include <opencv2/core.hpp>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "io/v4l2_source.h"
#include "../io/fake_v4l2_device.h"

// Every negotiated size and rate that differs from the request is logged at info level.
[[maybe_unused]] static const bool quiet = (spdlog::set_level(spdlog::level::err), true);

namespace {

struct Bytes {
  const uint8_t* data;
  size_t size;
  bool empty() const { return size == 0; }
  uint8_t byte() {
    if (!size) return 0;
    --size;
    return *data++;
  }
  uint32_t u32() {
    uint32_t v = 0;
    for (int b = 0; b < 4; ++b) v |= uint32_t{byte()} << (8 * b);
    return v;
  }
};

uint32_t pick_format(Bytes& in) {
  switch (in.byte() % 4) {
    case 0: return V4L2_PIX_FMT_YUYV;
    case 1: return V4L2_PIX_FMT_MJPEG;
    case 2: return V4L2_PIX_FMT_RGB24;
    default: return in.u32();
  }
}

class LyingDevice : public doppel::testing::FakeV4l2Device {
 public:
  explicit LyingDevice(Bytes& in) : in_(in) {}

  int ioctl(int fd, unsigned long request, void* arg) override {
    int r = FakeV4l2Device::ioctl(fd, request, arg);
    if (in_.empty()) return r;
    const uint8_t how = in_.byte();
    if (how < 0x80) return r;  // mostly honest
    if (how >= 0xf0) {
      static constexpr int kErrors[] = {EINVAL, EIO, ENODEV, EBUSY, EAGAIN, ENOMEM, EINTR, ENOTTY};
      errno = kErrors[how % 8];
      return -1;
    }
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto& c = *static_cast<v4l2_capability*>(arg);
        c.capabilities = c.device_caps = in_.u32();
        break;
      }
      case VIDIOC_ENUM_FMT:
        static_cast<v4l2_fmtdesc*>(arg)->pixelformat = pick_format(in_);
        r = 0;
        break;
      case VIDIOC_S_FMT:
      case VIDIOC_TRY_FMT: {
        auto& pix = static_cast<v4l2_format*>(arg)->fmt.pix;
        switch (how % 5) {
          case 0: pix.width = in_.u32(); break;
          case 1: pix.height = in_.u32(); break;
          case 2: pix.bytesperline = in_.u32(); break;
          case 3: pix.sizeimage = in_.u32(); break;
          default: pix.pixelformat = pick_format(in_); break;
        }
        break;
      }
      case VIDIOC_S_PARM: {
        auto& tpf = static_cast<v4l2_streamparm*>(arg)->parm.capture.timeperframe;
        tpf.numerator = in_.u32();
        tpf.denominator = in_.u32();
        break;
      }
      case VIDIOC_REQBUFS:
        static_cast<v4l2_requestbuffers*>(arg)->count = in_.byte();
        break;
      case VIDIOC_QUERYBUF: {
        auto& b = *static_cast<v4l2_buffer*>(arg);
        (how & 1 ? b.length : b.m.offset) = in_.u32();
        break;
      }
      case VIDIOC_DQBUF: {
        auto& b = *static_cast<v4l2_buffer*>(arg);
        switch (how % 4) {
          case 0: b.index = in_.byte(); break;
          case 1: b.bytesused = in_.u32(); break;
          case 2: b.sequence = in_.u32(); break;
          default: b.flags = in_.u32(); break;
        }
        break;
      }
      default:
        break;
    }
    return r;
  }

 private:
  Bytes& in_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doppel;
  Bytes in{data, size};
  auto device = std::make_shared<LyingDevice>(in);
  device->formats.clear();
  for (int n = in.byte() % 4; n > 0; --n) device->formats.push_back(pick_format(in));
  device->sizes = {{64, 48}, {32, 24}};
  if (in.byte() & 1) device->sizes.push_back({16 + 2 * (in.byte() % 64), 1 + in.byte() % 64});
  device->rates.clear();
  for (int n = in.byte() % 3; n > 0; --n) device->rates.push_back(in.byte() % 120);
  device->max_buffers = in.byte() % 9;
  device->yuyv_padding = in.byte() % 64;

  io::V4l2SourceSettings settings;
  settings.width = 1 + in.byte() % 96;
  settings.height = 1 + in.byte() % 96;
  settings.fps = 1 + in.byte() % 60;
  settings.format = static_cast<io::V4l2SourceSettings::Format>(in.byte() % 3);
  settings.buffers = 1 + in.byte() % 8;
  settings.frame_timeout = std::chrono::milliseconds(20);
  try {
    io::V4l2Source source("/dev/video0", settings, device);
    const VideoInfo& info = source.info();
    if (info.width < 1 || info.height < 1) std::abort();
    cv::Mat bgr;
    io::FrameMeta meta;
    for (int i = 0; i < 4 && source.read(bgr, meta); ++i)
      if (bgr.type() != CV_8UC3 || bgr.cols != info.width || bgr.rows != info.height) std::abort();
  } catch (const DeviceError&) {
  }
  if (!device->leak_free()) std::abort();
  return 0;
}
