#include "io/v4l2_source.h"

#include <fcntl.h>
#include <sys/mman.h>

#include <algorithm>
#include <limits>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <numeric>

#include <fmt/core.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/clock.h"
#include "core/error.h"

namespace doppel::io {

namespace {

constexpr auto kCapture = V4L2_BUF_TYPE_VIDEO_CAPTURE;

// Camera rates are whole numbers or NTSC-style fractions; milli-frames cover both closely enough
// for the driver to snap to what it supports.
Rational to_rational(double fps) {
  int num = static_cast<int>(std::lround(fps * 1000.0));
  int g = std::gcd(num, 1000);
  return {num / g, 1000 / g};
}

v4l2_format capture_format(uint32_t fourcc, const V4l2SourceSettings& settings) {
  v4l2_format fmt{};
  fmt.type = kCapture;
  fmt.fmt.pix.width = static_cast<uint32_t>(settings.width);
  fmt.fmt.pix.height = static_cast<uint32_t>(settings.height);
  fmt.fmt.pix.pixelformat = fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  return fmt;
}

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

V4l2SourceSettings V4l2SourceSettings::from_config(const Config& config) {
  V4l2SourceSettings s;
  s.width = static_cast<int>(config.get_int("input.v4l2.width", 1, kV4l2MaxSide));
  s.height = static_cast<int>(config.get_int("input.v4l2.height", 1, kV4l2MaxSide));
  s.fps = config.get_double("input.v4l2.fps", 0.1, 1000.0);
  s.format = parse_format(config.get_string("input.v4l2.format"));
  s.buffers = static_cast<int>(config.get_int("input.v4l2.buffers", 1, 32));
  return s;
}

V4l2SourceSettings::Format V4l2SourceSettings::parse_format(std::string_view text) {
  if (text == "auto") return Format::automatic;
  if (text == "yuyv") return Format::yuyv;
  if (text == "mjpeg") return Format::mjpeg;
  throw UsageError("config 'input.v4l2.format' = \"" + std::string(text) +
                   "\" is not one of: auto | yuyv | mjpeg");
}

V4l2Source::V4l2Source(std::string path, const V4l2SourceSettings& settings,
                       std::shared_ptr<V4l2Device> device)
    : path_(std::move(path)), device_(std::move(device)), timeout_(settings.frame_timeout) {
  // The destructor does not run for a half-built object, so undo a failed start here.
  try {
    start(settings);
  } catch (...) {
    release();
    throw;
  }
}

V4l2Source::~V4l2Source() {
  release();
}

void V4l2Source::start(const V4l2SourceSettings& settings) {
  fd_ = device_->open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    int err = errno;
    if (err == ENOENT || err == ENODEV || err == ENXIO) {
      throw DeviceError(path_ + ": no such device");
    }
    if (err == EACCES || err == EPERM) {
      throw DeviceError(path_ + ": permission denied (is this user in the 'video' group?)");
    }
    fail_ioctl("open", err);
  }

  v4l2_capability cap{};
  if (xioctl(*device_, fd_, VIDIOC_QUERYCAP, &cap) < 0) {
    if (errno == ENOTTY || errno == EINVAL) throw DeviceError(path_ + " is not a V4L2 device");
    fail_ioctl("VIDIOC_QUERYCAP", errno);
  }
  const auto* card = reinterpret_cast<const char*>(cap.card);
  uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  std::string name = path_ + " (" + std::string(card, strnlen(card, sizeof cap.card)) + ")";
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) throw DeviceError(name + " is not a capture device");
  if (!(caps & V4L2_CAP_STREAMING)) throw DeviceError(name + " does not support streaming");

  negotiate_format(settings);
  negotiate_rate(settings.fps);
  start_streaming(settings.buffers);

  info_.live = true;
  info_.pixel_format = fourcc_text(pixelformat_);
  info_.description = "V4L2 " + name;
}

void V4l2Source::negotiate_format(const V4l2SourceSettings& settings) {
  std::vector<uint32_t> offered;
  v4l2_fmtdesc desc{};
  desc.type = kCapture;
  for (; xioctl(*device_, fd_, VIDIOC_ENUM_FMT, &desc) == 0; desc.index++) {
    offered.push_back(desc.pixelformat);
  }
  if (errno != EINVAL) fail_ioctl("VIDIOC_ENUM_FMT", errno);

  auto offers = [&](uint32_t f) {
    return std::find(offered.begin(), offered.end(), f) != offered.end();
  };
  std::string list;
  for (uint32_t f : offered) list += (list.empty() ? "" : ", ") + fourcc_text(f);
  std::string offers_text = " (it offers: " + (list.empty() ? std::string("nothing") : list) + ")";

  using Format = V4l2SourceSettings::Format;
  uint32_t want = 0;
  if (settings.format == Format::automatic) {
    // MJPEG moves large frames over USB at full rate; YUYV often only at small sizes. YUYV wins
    // only where it has the requested size and MJPEG does not.
    bool mjpeg = offers(V4L2_PIX_FMT_MJPEG), yuyv = offers(V4L2_PIX_FMT_YUYV);
    if (!mjpeg && !yuyv) throw DeviceError(path_ + " offers neither MJPG nor YUYV" + offers_text);
    bool prefer_yuyv = yuyv && (!mjpeg || (delivers(V4L2_PIX_FMT_YUYV, settings) &&
                                           !delivers(V4L2_PIX_FMT_MJPEG, settings)));
    want = prefer_yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
  } else {
    want = settings.format == Format::mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV;
    if (!offers(want)) {
      throw DeviceError(path_ + " does not offer " + fourcc_text(want) + offers_text);
    }
  }

  v4l2_format fmt = capture_format(want, settings);
  if (xioctl(*device_, fd_, VIDIOC_S_FMT, &fmt) < 0) fail_ioctl("VIDIOC_S_FMT", errno);
  const auto& pix = fmt.fmt.pix;
  if (pix.pixelformat != want) {
    throw DeviceError(path_ + ": asked for " + fourcc_text(want) + ", the driver chose " +
                      fourcc_text(pix.pixelformat));
  }
  if (pix.width == 0 || pix.height == 0) {
    throw DeviceError(path_ + ": the driver set an empty size");
  }
  if (pix.width > kV4l2MaxSide || pix.height > kV4l2MaxSide) {
    throw DeviceError(fmt::format("{}: the driver set a size of {}x{}, more than {} a side", path_, pix.width,
                                  pix.height, kV4l2MaxSide));
  }
  if (want == V4L2_PIX_FMT_YUYV && pix.width % 2 != 0) {
    throw DeviceError(path_ + ": the driver set an odd YUYV width (" + std::to_string(pix.width) +
                      ")");
  }
  pixelformat_ = pix.pixelformat;
  info_.width = static_cast<int>(pix.width);
  info_.height = static_cast<int>(pix.height);
  bytesperline_ = std::max(static_cast<int>(pix.bytesperline), info_.width * 2);
  if (info_.width != settings.width || info_.height != settings.height) {
    spdlog::info("{}: asked for {}, the device delivers {}", path_,
                 size_text(settings.width, settings.height), size_text(info_.width, info_.height));
  }
}

bool V4l2Source::delivers(uint32_t fourcc, const V4l2SourceSettings& settings) {
  v4l2_format fmt = capture_format(fourcc, settings);
  const auto& pix = fmt.fmt.pix;
  return xioctl(*device_, fd_, VIDIOC_TRY_FMT, &fmt) == 0 && pix.pixelformat == fourcc &&
         static_cast<int>(pix.width) == settings.width &&
         static_cast<int>(pix.height) == settings.height;
}

void V4l2Source::negotiate_rate(double fps) {
  info_.fps = to_rational(fps);
  v4l2_streamparm parm{};
  parm.type = kCapture;
  parm.parm.capture.timeperframe = {static_cast<uint32_t>(info_.fps.den),
                                    static_cast<uint32_t>(info_.fps.num)};
  if (xioctl(*device_, fd_, VIDIOC_S_PARM, &parm) < 0 ||
      !(parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    spdlog::debug("{}: cannot set the frame rate; assuming {} fps", path_, fps);
    return;
  }
  const auto& tpf = parm.parm.capture.timeperframe;
  constexpr uint32_t kMaxTerm = std::numeric_limits<int>::max();
  if (tpf.numerator == 0 || tpf.denominator == 0 || tpf.numerator > kMaxTerm || tpf.denominator > kMaxTerm) return;
  Rational actual{static_cast<int>(tpf.denominator), static_cast<int>(tpf.numerator)};
  if (std::abs(actual.value() - info_.fps.value()) > 1e-3) {
    spdlog::info("{}: asked for {} fps, the device delivers {:g}", path_, fps, actual.value());
  }
  info_.fps = actual;
}

void V4l2Source::start_streaming(int count) {
  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(count);
  req.type = kCapture;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(*device_, fd_, VIDIOC_REQBUFS, &req) < 0) fail_ioctl("VIDIOC_REQBUFS", errno);
  if (req.count == 0) throw DeviceError(path_ + ": the driver granted no capture buffers");
  if (req.count < static_cast<uint32_t>(count)) {
    spdlog::debug("{}: asked for {} buffers, got {}", path_, count, req.count);
  }

  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = kCapture;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(*device_, fd_, VIDIOC_QUERYBUF, &buf) < 0) fail_ioctl("VIDIOC_QUERYBUF", errno);
    void* data = device_->mmap(buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (data == MAP_FAILED) fail_ioctl("mmap", errno);
    buffers_.push_back({data, buf.length});
  }
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = kCapture;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(*device_, fd_, VIDIOC_QBUF, &buf) < 0) fail_ioctl("VIDIOC_QBUF", errno);
  }
  int type = kCapture;
  if (xioctl(*device_, fd_, VIDIOC_STREAMON, &type) < 0) fail_ioctl("VIDIOC_STREAMON", errno);
  streaming_ = true;
}

void V4l2Source::release() {
  if (streaming_) {
    int type = kCapture;
    xioctl(*device_, fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const auto& b : buffers_) device_->munmap(b.data, b.length);
  buffers_.clear();
  if (fd_ >= 0) {
    device_->close(fd_);
    fd_ = -1;
  }
}

bool V4l2Source::read(cv::Mat& bgr, FrameMeta& meta) {
  v4l2_buffer buf{};
  cv::Mat frame;  // a fresh image per frame: the caller may still hold the previous one
  // A camera whose every frame fails to decode has stalled as surely as one that sends none.
  const auto deadline = SteadyClock::now() + timeout_;
  for (;;) {
    if (SteadyClock::now() > deadline) {
      throw DeviceError(fmt::format("{}: no frame it could decode for {:g} s at frame {} ({} corrupt)", path_,
                                    static_cast<double>(timeout_.count()) / 1000.0, delivered_, dropped_corrupt_));
    }
    dequeue(buf);
    bool ok = !(buf.flags & V4L2_BUF_FLAG_ERROR) && decode(buf, frame);
    count_sequence(buf.sequence);
    // Unplugged just after a good frame: deliver it, the next read finds the device gone.
    if (xioctl(*device_, fd_, VIDIOC_QBUF, &buf) < 0 && !(ok && errno == ENODEV)) {
      if (errno == ENODEV) fail_unplugged();
      fail_ioctl("VIDIOC_QBUF", errno);
    }
    if (ok) break;
    ++dropped_corrupt_;
  }

  int64_t capture_ns = now_ns();
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    // The driver stamps with CLOCK_MONOTONIC, which is what steady_clock reads on Linux.
    capture_ns =
        int64_t{buf.timestamp.tv_sec} * 1'000'000'000 + int64_t{buf.timestamp.tv_usec} * 1000;
  }
  if (delivered_ == 0) first_capture_ns_ = capture_ns;
  meta.capture_ns = capture_ns;
  meta.pts = static_cast<double>(capture_ns - first_capture_ns_) * 1e-9;
  meta.dropped_by_device = dropped_by_device_;
  meta.dropped_corrupt = dropped_corrupt_;
  dropped_by_device_ = dropped_corrupt_ = 0;
  ++delivered_;
  bgr = frame;
  return true;
}

void V4l2Source::dequeue(v4l2_buffer& buf) {
  const auto deadline = SteadyClock::now() + timeout_;
  for (;;) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
    pollfd p{fd_, POLLIN, 0};
    int r = device_->poll(&p, 1, static_cast<int>(std::clamp<int64_t>(left.count(), 0, 1 << 30)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail_ioctl("poll", errno);
    if (r == 0) {
      throw DeviceError(fmt::format("{}: no frame for {:g} s at frame {}", path_,
                                    static_cast<double>(timeout_.count()) / 1000.0, delivered_));
    }
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) fail_unplugged();

    buf = {};
    buf.type = kCapture;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(*device_, fd_, VIDIOC_DQBUF, &buf) == 0) return;
    if (errno == EAGAIN) continue;
    if (errno == ENODEV || errno == EIO) fail_unplugged();
    throw DeviceError(path_ + ": VIDIOC_DQBUF failed at frame " + std::to_string(delivered_) +
                      ": " + std::strerror(errno));
  }
}

bool V4l2Source::decode(const v4l2_buffer& buf, cv::Mat& bgr) const {
  if (buf.index >= buffers_.size()) return false;
  const auto& b = buffers_[buf.index];
  auto* data = static_cast<uint8_t*>(b.data);
  size_t used = std::min<size_t>(buf.bytesused, b.length);
  const int w = info_.width, h = info_.height;
  if (pixelformat_ == V4L2_PIX_FMT_YUYV) {
    if (used < static_cast<size_t>(bytesperline_) * (h - 1) + static_cast<size_t>(w) * 2) {
      return false;
    }
    cv::cvtColor(cv::Mat(h, w, CV_8UC2, data, static_cast<size_t>(bytesperline_)), bgr,
                 cv::COLOR_YUV2BGR_YUYV);
    return true;
  }
  if (used == 0) return false;
  bgr = cv::imdecode(cv::Mat(1, static_cast<int>(used), CV_8UC1, data), cv::IMREAD_COLOR);
  return !bgr.empty() && bgr.cols == w && bgr.rows == h;
}

void V4l2Source::count_sequence(uint32_t sequence) {
  // Unsigned arithmetic absorbs the counter's wrap; a backwards step (driver restart, or a
  // driver that leaves it at 0) shows up as a huge gap and is not a drop.
  uint32_t gap = sequence - last_sequence_ - 1;
  if (have_sequence_ && gap < 0x80000000u) dropped_by_device_ += gap;
  have_sequence_ = true;
  last_sequence_ = sequence;
}

void V4l2Source::fail_unplugged() const {
  throw DeviceError(path_ + ": device unplugged at frame " + std::to_string(delivered_));
}

void V4l2Source::fail_ioctl(const char* what, int err) const {
  if (err == EBUSY) throw DeviceError(path_ + ": device busy (another program is using it)");
  throw DeviceError(path_ + ": " + what + " failed: " + std::strerror(err));
}

}  // namespace doppel::io
