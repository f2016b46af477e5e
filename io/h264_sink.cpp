#include "io/h264_sink.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include <array>

#include <fmt/format.h>

#include "core/error.h"
#include "io/input_checks.h"
#include "io/video_file_source.h"

namespace doppel::io {
namespace {

std::string av_error(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  av_strerror(code, text.data(), text.size());
  return text.data();
}

// Sends one frame (nullptr: the end) and writes every packet the encoder has ready.
void encode(AVCodecContext* codec, AVFrame* frame, AVPacket* packet, AVFormatContext* format, AVStream* stream,
            const std::string& path) {
  int rc = avcodec_send_frame(codec, frame);
  if (rc < 0) throw OutputError(fmt::format("{}: the encoder refused a frame: {}", path, av_error(rc)));
  while ((rc = avcodec_receive_packet(codec, packet)) == 0) {
    // One frame long: without a duration the mp4 muxer gives the last frame none, and its edit
    // list (B-frames delay the start) then leaves that frame out.
    if (packet->duration == 0) packet->duration = 1;
    av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
    packet->stream_index = stream->index;
    rc = av_interleaved_write_frame(format, packet);  // takes the packet's data, leaves it blank
    if (rc < 0) throw OutputError(fmt::format("{}: cannot write: {}", path, av_error(rc)));
  }
  if (rc != AVERROR(EAGAIN) && rc != AVERROR_EOF) throw OutputError(fmt::format("{}: the encoder failed: {}", path, av_error(rc)));
}

}  // namespace

bool is_h264_container(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".m4v";
}

struct H264FileSink::Impl {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* convert = nullptr;
  int64_t frames = 0;
  bool header_written = false;
  bool closed = false;

  ~Impl() {
    sws_freeContext(convert);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }
};

H264FileSink::H264FileSink(std::string path, H264Options options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.crf < 0 || options_.crf > 51)
    throw UsageError(fmt::format("config 'output.h264_crf' = {}: must be 0 (lossless) to 51", options_.crf));
  if (options_.threads < 1) throw UsageError(fmt::format("H.264 encoder: {} threads (need at least 1)", options_.threads));
}

H264FileSink::~H264FileSink() = default;

void H264FileSink::open(const VideoInfo& info) {
  check_writable_path(path_);
  if (info.width < 1 || info.height < 1)
    throw OutputError(fmt::format("{}: cannot encode {}x{} frames", path_, info.width, info.height));
  route_ffmpeg_logs();
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  if (!encoder) throw OutputError(path_ + ": this FFmpeg has no libx264 encoder; set output.fourcc (e.g. mp4v)");
  int rc = avformat_alloc_output_context2(&m.format, nullptr, nullptr, path_.c_str());
  if (rc < 0 || !m.format) throw OutputError(fmt::format("{}: FFmpeg knows no container for this name: {}", path_, av_error(rc)));
  m.stream = avformat_new_stream(m.format, nullptr);
  m.codec = avcodec_alloc_context3(encoder);
  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  if (!m.stream || !m.codec || !m.frame || !m.packet) throw OutputError(path_ + ": out of memory setting up the encoder");

  const Rational fps = info.fps.valid() ? info.fps : Rational{25, 1};
  const bool even = info.width % 2 == 0 && info.height % 2 == 0;
  m.codec->width = info.width;
  m.codec->height = info.height;
  m.codec->pix_fmt = even ? AV_PIX_FMT_YUV420P : AV_PIX_FMT_YUV444P;
  m.codec->time_base = {fps.den, fps.num};
  m.codec->framerate = {fps.num, fps.den};
  m.codec->thread_count = options_.threads;
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER) m.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* settings = nullptr;
  av_dict_set(&settings, "preset", options_.preset.c_str(), 0);
  av_dict_set_int(&settings, "crf", options_.crf, 0);
  if (!options_.tune.empty()) av_dict_set(&settings, "tune", options_.tune.c_str(), 0);
  rc = avcodec_open2(m.codec, encoder, &settings);
  av_dict_free(&settings);
  if (rc < 0)
    throw UsageError(fmt::format("{}: libx264 refuses preset \"{}\" or tune \"{}\" (config output.h264_preset: "
                                 "ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, veryslow, "
                                 "placebo; output.h264_tune: \"\", zerolatency, film, animation, grain, stillimage, "
                                 "fastdecode, psnr, ssim): {}",
                                 path_, options_.preset, options_.tune, av_error(rc)));
  rc = avcodec_parameters_from_context(m.stream->codecpar, m.codec);
  if (rc < 0) throw OutputError(fmt::format("{}: {}", path_, av_error(rc)));
  m.stream->time_base = m.codec->time_base;

  m.frame->format = m.codec->pix_fmt;
  m.frame->width = info.width;
  m.frame->height = info.height;
  rc = av_frame_get_buffer(m.frame, 0);
  if (rc < 0) throw OutputError(fmt::format("{}: {}", path_, av_error(rc)));
  // BT.601 video range, as FFmpeg's own bgr24 → yuv420p default and what players assume.
  m.convert = sws_getContext(info.width, info.height, AV_PIX_FMT_BGR24, info.width, info.height, m.codec->pix_fmt,
                             SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!m.convert) throw OutputError(path_ + ": libswscale cannot convert BGR to the encoder's format");

  rc = avio_open(&m.format->pb, path_.c_str(), AVIO_FLAG_WRITE);
  if (rc < 0) throw OutputError(fmt::format("{}: cannot open for writing: {}", path_, av_error(rc)));
  // MP4 and MOV fragmented, a fragment a second: a run that ends early (a full disk, a kill)
  // leaves a file that plays up to its last fragment, where a plain MP4 has nothing readable
  // without the index written at its end.
  AVDictionary* muxing = nullptr;
  const std::string muxer = m.format->oformat->name;
  if (muxer == "mp4" || muxer == "mov" || muxer == "ipod") {
    av_dict_set(&muxing, "movflags", "frag_keyframe+empty_moov+default_base_moof", 0);
    av_dict_set(&muxing, "frag_duration", "1000000", 0);
  }
  rc = avformat_write_header(m.format, &muxing);
  av_dict_free(&muxing);
  if (rc < 0) throw OutputError(fmt::format("{}: cannot write the header: {}", path_, av_error(rc)));
  m.header_written = true;
}

void H264FileSink::write(const cv::Mat& bgr) {
  if (!impl_ || !impl_->header_written) throw std::logic_error("H264FileSink::write before open");
  Impl& m = *impl_;
  if (bgr.type() != CV_8UC3 || bgr.cols != m.codec->width || bgr.rows != m.codec->height)
    throw OutputError(fmt::format("{}: frame {} is {}x{} {}, the stream is {}x{} BGR", path_, m.frames, bgr.cols,
                                  bgr.rows, cv::typeToString(bgr.type()), m.codec->width, m.codec->height));
  // The encoder may still hold the last frame's buffer (its lookahead): write into a fresh one.
  int rc = av_frame_make_writable(m.frame);
  if (rc < 0) throw OutputError(fmt::format("{}: {}", path_, av_error(rc)));
  const uint8_t* planes[1] = {bgr.data};
  const int strides[1] = {static_cast<int>(bgr.step)};
  sws_scale(m.convert, planes, strides, 0, bgr.rows, m.frame->data, m.frame->linesize);
  m.frame->pts = m.frames++;
  encode(m.codec, m.frame, m.packet, m.format, m.stream, path_);
}

void H264FileSink::close() {
  if (!impl_ || impl_->closed || !impl_->header_written) return;
  Impl& m = *impl_;
  m.closed = true;
  encode(m.codec, nullptr, m.packet, m.format, m.stream, path_);
  int rc = av_write_trailer(m.format);
  if (rc < 0) throw OutputError(fmt::format("{}: cannot write the trailer: {}", path_, av_error(rc)));
  rc = avio_closep(&m.format->pb);
  if (rc < 0) throw OutputError(fmt::format("{}: cannot close: {}", path_, av_error(rc)));
}

}  // namespace doppel::io
