// A scriptable stand-in for one V4L2 device node: a camera (formats, sizes, rates, mmap buffers
// filled with a known pattern, drops, corrupt frames, unplugging) or a v4l2loopback output that
// records what is written. It counts descriptors and mappings so tests can check for leaks.
#pragma once

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/v4l2_device.h"

namespace doppel::testing {

// Smooth in both directions, so chroma subsampling and JPEG lose little, and shifting with the
// frame index, so a test can tell which frame it got.
inline cv::Mat test_pattern(int width, int height, int64_t index) {
  cv::Mat bgr(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double b = 30 + 190.0 * x / std::max(1, width - 1);
      double g = 30 + 190.0 * y / std::max(1, height - 1);
      double r = 128 + 90 * std::sin(2 * std::numbers::pi *
                                     (x + y + 8.0 * static_cast<double>(index)) / 200);
      bgr.at<cv::Vec3b>(y, x) = {cv::saturate_cast<uint8_t>(b), cv::saturate_cast<uint8_t>(g),
                                 cv::saturate_cast<uint8_t>(r)};
    }
  }
  return bgr;
}

// BT.601 studio swing in floating point: an encoder independent of the sink's integer one.
inline void encode_yuyv(const cv::Mat& bgr, uint8_t* out, size_t bytesperline) {
  auto y_of = [](const cv::Vec3b& p) {
    return 16 + (65.481 * p[2] + 128.553 * p[1] + 24.966 * p[0]) / 255;
  };
  auto u_of = [](const cv::Vec3b& p) {
    return 128 + (-37.797 * p[2] - 74.203 * p[1] + 112.0 * p[0]) / 255;
  };
  auto v_of = [](const cv::Vec3b& p) {
    return 128 + (112.0 * p[2] - 93.786 * p[1] - 18.214 * p[0]) / 255;
  };
  for (int y = 0; y < bgr.rows; ++y) {
    uint8_t* o = out + static_cast<size_t>(y) * bytesperline;
    for (int x = 0; x < bgr.cols; x += 2) {
      const auto& p0 = bgr.at<cv::Vec3b>(y, x);
      const auto& p1 = bgr.at<cv::Vec3b>(y, x + 1);
      *o++ = cv::saturate_cast<uint8_t>(y_of(p0));
      *o++ = cv::saturate_cast<uint8_t>((u_of(p0) + u_of(p1)) / 2);
      *o++ = cv::saturate_cast<uint8_t>(y_of(p1));
      *o++ = cv::saturate_cast<uint8_t>((v_of(p0) + v_of(p1)) / 2);
    }
  }
}

class FakeV4l2Device : public io::V4l2Device {
 public:
  // ---- what the device is and does (set before use) ----
  std::string path = "/dev/video0";
  std::string card = "Fake Camera";
  uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  int open_errno = 0;  // open fails with this (the node exists)
  std::vector<uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  std::vector<cv::Size> sizes = {{320, 240}, {160, 120}};
  std::map<uint32_t, std::vector<cv::Size>> format_sizes;  // a format's own sizes, if not `sizes`
  std::vector<int> rates = {30, 15};                       // empty: VIDIOC_S_PARM is not supported
  unsigned long busy_request = 0;                          // this ioctl fails with EBUSY
  uint32_t max_buffers = 8;
  uint32_t yuyv_padding = 0;          // bytes after each YUYV line
  std::set<uint32_t> skipped;         // sequence numbers the driver never delivers
  std::set<uint32_t> corrupt;         // delivered as a JPEG cut short after its header
  std::set<uint32_t> error_flagged;   // delivered with V4L2_BUF_FLAG_ERROR
  int64_t unplug_after = -1;          // buffers dequeued before the device disappears
  bool unplug_shows_in_poll = false;  // unplugged: poll says POLLERR|POLLHUP, else DQBUF fails
  int64_t stall_after = -1;           // buffers dequeued before frames stop coming
  bool monotonic_timestamps = true;
  int64_t frame_interval_us = 40000;  // timestamp step between sequence numbers
  int interrupt_every = 0;            // every n-th ioctl/poll fails with EINTR
  int write_eagain = 0;               // the first n writes fail with EAGAIN
  int64_t remove_after_writes = -1;   // writes accepted before ENODEV
  int write_errno = 0;                // every write fails with this

  // ---- what happened ----
  int opens = 0, closes = 0, mmaps = 0, munmaps = 0, streamons = 0, streamoffs = 0;
  std::set<int> open_fds;
  std::multimap<void*, size_t> mapped;  // a driver may hand out one buffer twice: each mapping counts
  uint32_t requested_buffers = 0;
  v4l2_format format{};                       // as last set by VIDIOC_S_FMT
  v4l2_streamparm parm{};                     // as last set by VIDIOC_S_PARM
  std::vector<std::vector<uint8_t>> written;  // one entry per successful write()
  int64_t dequeued = 0;

  bool leak_free() const {
    return open_fds.empty() && mapped.empty() && opens == closes && mmaps == munmaps;
  }

  int open(const char* p, int) override {
    if (p != path) return fail(ENOENT);
    if (open_errno) return fail(open_errno);
    ++opens;
    int fd = next_fd_++;
    open_fds.insert(fd);
    return fd;
  }

  int close(int fd) override {
    if (!open_fds.erase(fd)) return fail(EBADF);
    ++closes;
    streaming_ = false;
    queue_.clear();
    return 0;
  }

  int ioctl(int fd, unsigned long request, void* arg) override {
    if (!open_fds.count(fd)) return fail(EBADF);
    if (interrupted()) return fail(EINTR);
    if (request == busy_request) return fail(EBUSY);
    switch (request) {
      case VIDIOC_QUERYCAP:
        return querycap(*static_cast<v4l2_capability*>(arg));
      case VIDIOC_ENUM_FMT:
        return enum_fmt(*static_cast<v4l2_fmtdesc*>(arg));
      case VIDIOC_S_FMT:
        return s_fmt(*static_cast<v4l2_format*>(arg), true);
      case VIDIOC_TRY_FMT:
        return s_fmt(*static_cast<v4l2_format*>(arg), false);
      case VIDIOC_S_PARM:
        return s_parm(*static_cast<v4l2_streamparm*>(arg));
      case VIDIOC_REQBUFS:
        return reqbufs(*static_cast<v4l2_requestbuffers*>(arg));
      case VIDIOC_QUERYBUF:
        return querybuf(*static_cast<v4l2_buffer*>(arg));
      case VIDIOC_QBUF:
        return qbuf(*static_cast<v4l2_buffer*>(arg));
      case VIDIOC_DQBUF:
        return dqbuf(*static_cast<v4l2_buffer*>(arg));
      case VIDIOC_STREAMON:
        if (buffers_.empty()) return fail(EINVAL);
        ++streamons;
        streaming_ = true;
        return 0;
      case VIDIOC_STREAMOFF:
        ++streamoffs;
        streaming_ = false;
        queue_.clear();
        return 0;
      default:
        return fail(ENOTTY);
    }
  }

  void* mmap(size_t length, int, int, int fd, off_t offset) override {
    if (!open_fds.count(fd)) return fail_map(EBADF);
    auto index = static_cast<size_t>(offset) / kPage;
    if (offset % kPage || index >= buffers_.size() || length != buffers_[index].size()) {
      return fail_map(EINVAL);
    }
    ++mmaps;
    mapped.emplace(buffers_[index].data(), length);
    return buffers_[index].data();
  }

  int munmap(void* addr, size_t length) override {
    auto it = mapped.find(addr);
    if (it == mapped.end() || it->second != length) return fail(EINVAL);
    mapped.erase(it);
    ++munmaps;
    return 0;
  }

  int poll(pollfd* fds, nfds_t, int) override {
    if (interrupted()) return fail(EINTR);
    fds->revents = 0;
    if (!capture()) {
      fds->revents = POLLOUT;
      return 1;
    }
    if ((unplugged_ || unplug_due()) && unplug_shows_in_poll) {
      fds->revents = POLLERR | POLLHUP;
      return 1;
    }
    // A real device also reports POLLERR when it is not streaming or has no buffer queued.
    if (!unplugged_ && (!streaming_ || queue_.empty())) {
      fds->revents = POLLERR;
      return 1;
    }
    if (stall_after >= 0 && dequeued >= stall_after) return 0;  // the timeout, without the wait
    fds->revents = POLLIN;
    return 1;
  }

  ssize_t write(int fd, const void* data, size_t size) override {
    if (!open_fds.count(fd)) return fail(EBADF);
    if (remove_after_writes >= 0 && static_cast<int64_t>(written.size()) >= remove_after_writes) {
      return fail(ENODEV);
    }
    if (write_errno) return fail(write_errno);
    if (write_eagain > 0) {
      --write_eagain;
      return fail(EAGAIN);
    }
    const auto* p = static_cast<const uint8_t*>(data);
    written.emplace_back(p, p + size);
    return static_cast<ssize_t>(size);
  }

 private:
  static constexpr size_t kPage = 4096;

  static int fail(int err) {
    errno = err;
    return -1;
  }
  static void* fail_map(int err) {
    errno = err;
    return MAP_FAILED;
  }

  bool capture() const { return capabilities & V4L2_CAP_VIDEO_CAPTURE; }
  bool unplug_due() const { return unplug_after >= 0 && dequeued >= unplug_after; }
  bool interrupted() { return interrupt_every > 0 && ++calls_ % interrupt_every == 0; }

  int querycap(v4l2_capability& cap) const {
    cap = {};
    std::strncpy(reinterpret_cast<char*>(cap.driver), "fake", sizeof cap.driver - 1);
    std::strncpy(reinterpret_cast<char*>(cap.card), card.c_str(), sizeof cap.card - 1);
    cap.capabilities = capabilities | V4L2_CAP_DEVICE_CAPS;
    cap.device_caps = capabilities;
    return 0;
  }

  int enum_fmt(v4l2_fmtdesc& d) const {
    if (d.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d.index >= formats.size()) return fail(EINVAL);
    d.pixelformat = formats[d.index];
    return 0;
  }

  // VIDIOC_S_FMT when `set`, else VIDIOC_TRY_FMT.
  int s_fmt(v4l2_format& f, bool set) {
    if (f.type == V4L2_BUF_TYPE_VIDEO_OUTPUT && !capture()) {
      if (set) format = f;
      return 0;
    }
    if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || !capture() || formats.empty()) return fail(EINVAL);
    auto& pix = f.fmt.pix;
    // Like drivers: an unsupported format becomes the first one, the size the nearest one.
    if (std::find(formats.begin(), formats.end(), pix.pixelformat) == formats.end()) {
      pix.pixelformat = formats[0];
    }
    auto own = format_sizes.find(pix.pixelformat);
    const auto& offered = own != format_sizes.end() ? own->second : sizes;
    cv::Size best = offered.at(0);
    auto distance = [&](cv::Size s) {
      return std::abs(s.width - static_cast<int>(pix.width)) +
             std::abs(s.height - static_cast<int>(pix.height));
    };
    for (auto s : offered) {
      if (distance(s) < distance(best)) best = s;
    }
    pix.width = static_cast<uint32_t>(best.width);
    pix.height = static_cast<uint32_t>(best.height);
    pix.field = V4L2_FIELD_NONE;
    bool yuyv = pix.pixelformat == V4L2_PIX_FMT_YUYV;
    pix.bytesperline = yuyv ? pix.width * 2 + yuyv_padding : 0;
    pix.sizeimage = yuyv ? pix.bytesperline * pix.height : pix.width * pix.height * 3;
    if (set) format = f;
    return 0;
  }

  int s_parm(v4l2_streamparm& p) {
    if (p.type == V4L2_BUF_TYPE_VIDEO_OUTPUT && !capture()) {
      parm = p;
      return 0;
    }
    if (rates.empty()) return fail(ENOTTY);
    auto& tpf = p.parm.capture.timeperframe;
    double want = tpf.numerator ? static_cast<double>(tpf.denominator) / tpf.numerator : rates[0];
    int best = rates[0];
    for (int r : rates) {
      if (std::abs(r - want) < std::abs(best - want)) best = r;
    }
    p.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
    tpf = {1, static_cast<uint32_t>(best)};
    parm = p;
    return 0;
  }

  int reqbufs(v4l2_requestbuffers& r) {
    if (r.memory != V4L2_MEMORY_MMAP || !capture()) return fail(EINVAL);
    if (!mapped.empty() || streaming_) return fail(EBUSY);
    requested_buffers = r.count;
    r.count = std::min(r.count, max_buffers);
    buffers_.assign(r.count, std::vector<uint8_t>(format.fmt.pix.sizeimage));
    return 0;
  }

  int querybuf(v4l2_buffer& b) const {
    if (b.index >= buffers_.size()) return fail(EINVAL);
    b.length = static_cast<uint32_t>(buffers_[b.index].size());
    b.m.offset = static_cast<uint32_t>(b.index * kPage);
    b.flags = V4L2_BUF_FLAG_MAPPED;
    return 0;
  }

  int qbuf(const v4l2_buffer& b) {
    if (unplugged_) return fail(ENODEV);
    if (b.index >= buffers_.size() || std::count(queue_.begin(), queue_.end(), b.index)) {
      return fail(EINVAL);
    }
    queue_.push_back(b.index);
    return 0;
  }

  int dqbuf(v4l2_buffer& b) {
    if (unplugged_ || unplug_due()) {
      unplugged_ = true;
      return fail(ENODEV);
    }
    if (!streaming_) return fail(EINVAL);
    if (queue_.empty() || (stall_after >= 0 && dequeued >= stall_after)) return fail(EAGAIN);
    while (skipped.count(sequence_)) ++sequence_;
    uint32_t index = queue_.front();
    queue_.pop_front();
    b.index = index;
    b.sequence = sequence_;
    b.bytesused = fill(buffers_[index], sequence_);
    b.length = static_cast<uint32_t>(buffers_[index].size());
    b.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_DONE |
              (monotonic_timestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
                                    : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
              (error_flagged.count(sequence_) ? V4L2_BUF_FLAG_ERROR : 0);
    if (monotonic_timestamps) {
      int64_t us = 1'000'000'000 + int64_t{sequence_} * frame_interval_us;
      b.timestamp = {static_cast<time_t>(us / 1'000'000), static_cast<suseconds_t>(us % 1'000'000)};
    }
    ++sequence_;
    ++dequeued;
    unplugged_ = unplug_due();  // gone before this buffer can be queued again
    return 0;
  }

  // Writes frame `sequence` into a buffer; returns bytesused.
  uint32_t fill(std::vector<uint8_t>& buffer, uint32_t sequence) const {
    const auto& pix = format.fmt.pix;
    cv::Mat bgr = test_pattern(static_cast<int>(pix.width), static_cast<int>(pix.height), sequence);
    if (pix.pixelformat == V4L2_PIX_FMT_YUYV) {
      std::fill(buffer.begin(), buffer.end(), 0xab);  // padding a stride bug would show
      encode_yuyv(bgr, buffer.data(), pix.bytesperline);
      return static_cast<uint32_t>(buffer.size());
    }
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95});
    if (corrupt.count(sequence)) jpeg.resize(100);
    size_t n = std::min(jpeg.size(), buffer.size());
    std::memcpy(buffer.data(), jpeg.data(), n);
    return static_cast<uint32_t>(n);
  }

  int next_fd_ = 100;
  int64_t calls_ = 0;
  std::vector<std::vector<uint8_t>> buffers_;
  std::deque<uint32_t> queue_;
  bool streaming_ = false;
  bool unplugged_ = false;
  uint32_t sequence_ = 0;
};

}  // namespace doppel::testing
