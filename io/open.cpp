#include "io/open.h"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "io/byte_stream.h"
#include "io/h264_sink.h"
#include "io/image_sequence.h"
#include "io/image_sink.h"
#include "io/input_checks.h"
#include "io/simple_sinks.h"
#include "io/v4l2_sink.h"
#include "io/v4l2_source.h"
#include "io/video_file_source.h"
#include "io/y4m_sink.h"
#include "io/y4m_source.h"

namespace doppel::io {

namespace fs = std::filesystem;

namespace {

bool starts_with(const std::string& s, std::string_view prefix) { return s.rfind(prefix, 0) == 0; }

bool is_v4l2_path(const std::string& s) { return starts_with(s, "/dev/video"); }

// A y4m stream is recognised by its signature whatever the file is called.
bool has_y4m_signature(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char head[9] = {};
  bool y4m = ::read(fd, head, sizeof head) == 9 && std::string_view(head, 9) == "YUV4MPEG2";
  ::close(fd);
  return y4m;
}

std::unique_ptr<Source> y4m_source(const std::string& path, const std::atomic<bool>* cancel) {
  if (path != "-") check_readable_file(path);
  auto reader = FdReader::open(path);
  reader->set_cancel(cancel);
  return std::make_unique<Y4mSource>(std::move(reader));
}

}  // namespace

std::unique_ptr<Source> open_source(const std::string& spec, const Config& config,
                                    const std::atomic<bool>* cancel) {
  if (spec.empty()) throw UsageError("--input: empty");
  if (spec == "-") return y4m_source(spec, cancel);
  if (starts_with(spec, "y4m:")) return y4m_source(spec.substr(4), cancel);
  if (starts_with(spec, "v4l2:") || is_v4l2_path(spec)) {
    std::string dev = starts_with(spec, "v4l2:") ? spec.substr(5) : spec;
    return std::make_unique<V4l2Source>(dev, V4l2SourceSettings::from_config(config));
  }
  double fps = config.get_double("input.fps", 0.001, 1000.0);
  if (is_sequence_pattern(spec) || has_image_extension(spec)) {
    return std::make_unique<ImageSequenceSource>(spec, fps);
  }
  check_readable_file(spec);
  if (lower_extension(spec) == ".y4m" || has_y4m_signature(spec)) return y4m_source(spec, cancel);
  return std::make_unique<VideoFileSource>(spec);
}

SinkKind sink_kind(const std::string& spec) {
  if (spec == "-" || starts_with(spec, "y4m:")) return SinkKind::y4m;
  if (starts_with(spec, "raw:")) return SinkKind::raw;
  if (spec == "null" || spec == "null:") return SinkKind::null;
  if (starts_with(spec, "v4l2:") || is_v4l2_path(spec)) return SinkKind::v4l2;
  if (lower_extension(spec) == ".y4m") return SinkKind::y4m;
  std::error_code ec;
  if (spec.back() == '/' || fs::is_directory(spec, ec) || is_sequence_pattern(spec)) {
    return SinkKind::png_sequence;
  }
  if (has_image_extension(spec)) return SinkKind::image;
  return SinkKind::video_file;
}

std::unique_ptr<Sink> make_sink(const std::string& spec, const Config& config) {
  if (spec.empty()) throw UsageError("--output: empty");
  auto path_after_prefix = [&](size_t n) {
    std::string p = spec.substr(n);
    if (p.empty()) throw UsageError("--output " + spec + ": missing path after '" + spec.substr(0, n) + "'");
    return p;
  };
  switch (sink_kind(spec)) {
    case SinkKind::y4m: {
      std::string path = starts_with(spec, "y4m:") ? path_after_prefix(4) : spec;
      if (path != "-") check_writable_path(path);
      return std::make_unique<Y4mSink>(FdWriter::open(path), config.get_string("output.y4m_chroma"));
    }
    case SinkKind::raw: {
      std::string path = path_after_prefix(4);
      if (path != "-") check_writable_path(path);
      return std::make_unique<RawSink>(FdWriter::open(path));
    }
    case SinkKind::null:
      return std::make_unique<NullSink>();
    case SinkKind::v4l2: {
      std::string dev = starts_with(spec, "v4l2:") ? path_after_prefix(5) : spec;
      return std::make_unique<V4l2Sink>(dev, config.get_string("output.v4l2_format"));
    }
    case SinkKind::png_sequence:
      return std::make_unique<PngSequenceSink>(spec);
    case SinkKind::image:
      return std::make_unique<ImageSink>(spec);
    case SinkKind::video_file: {
      const std::string fourcc = config.get_string("output.fourcc");
      if (fourcc == "auto" && is_h264_container(spec)) {
        H264Options h264;
        h264.preset = config.get_string("output.h264_preset");
        h264.tune = config.get_string("output.h264_tune");
        h264.crf = static_cast<int>(config.get_int("output.h264_crf", 0, 51));
        h264.threads = static_cast<int>(config.get_int("output.h264_threads", 1, 64));
        return std::make_unique<H264FileSink>(spec, h264);
      }
      return std::make_unique<VideoFileSink>(spec, fourcc);
    }
  }
  throw UsageError("--output " + spec + ": not understood");
}

std::string source_spec_help() {
  return "Inputs (--input):\n"
         "  -                  y4m (YUV4MPEG2) on stdin, e.g. `ffmpeg -i in.mp4 -f yuv4mpegpipe - |`\n"
         "  y4m:PATH, *.y4m    y4m file (also any file that starts with the y4m signature)\n"
         "  /dev/videoN        V4L2 camera (live: drops when behind; see [input.v4l2])\n"
         "  DIR, GLOB, %05d    image sequence: a folder, `frames/*.png` or `frames/%05d.png`,\n"
         "                     natural order, at input.fps; a single image is a 1-frame sequence\n"
         "  FILE               video file decoded by OpenCV/FFmpeg (mp4, avi, mkv, …)\n";
}

std::string sink_spec_help() {
  return "Outputs (--output):\n"
         "  -                  y4m on stdout, e.g. `| ffmpeg -i - out.mp4` (output.y4m_chroma)\n"
         "  y4m:PATH, *.y4m    y4m file\n"
         "  raw:-, raw:PATH    packed bgr24, no header (--print-ffmpeg shows the ffmpeg command)\n"
         "  /dev/videoN        V4L2 output, e.g. a v4l2loopback virtual camera\n"
         "  DIR/, %05d.png     image sequence (a folder gets 000000.png, 000001.png, …; the pattern's\n"
         "                     extension chooses the format)\n"
         "  FILE.png|jpg|bmp|tiff|webp  one image: the frame of a one-frame input (a photo, --frames 1);\n"
         "                     refused before the first frame if the input holds more; from a pipe of\n"
         "                     unknown length, the run ends with exit 2 at the second frame; from a live\n"
         "                     camera, the latest frame (the file replaced whole each frame)\n"
         "  null               discard (benchmarks)\n"
         "  FILE               video file: .mp4/.mkv/.mov/.m4v as H.264 through FFmpeg's libx264\n"
         "                     (output.h264_preset, h264_tune, h264_crf, h264_threads); .avi as\n"
         "                     MJPG; any other output.fourcc through OpenCV/FFmpeg\n";
}

}  // namespace doppel::io
