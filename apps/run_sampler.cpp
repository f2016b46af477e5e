#include "apps/run_sampler.h"

#include <chrono>
#include <condition_variable>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "stream/resources.h"

namespace doppel::apps {

namespace {

std::ofstream create(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw OutputError(path.string() + ": cannot write the run's samples");
  return out;
}

constexpr const char* kColumns =
    "seconds,offered,written,dropped,rss_mb,cpu_seconds,cpu_percent,frames,latency_p50_ms,latency_p95_ms,"
    "latency_max_ms";

}  // namespace

RunSampler::RunSampler(std::filesystem::path prefix, std::string title, double interval_seconds)
    : prefix_(std::move(prefix)), title_(std::move(title)), interval_(interval_seconds) {
  rows_ = create(prefix_.string() + ".csv");
  frames_ = create(prefix_.string() + "_frames.csv");
  frames_ << "written_seconds,latency_ms\n";
}

void RunSampler::written(const FramePacket& packet, int64_t written_ns) {
  std::lock_guard lock(mutex_);
  recent_.emplace_back(written_ns, written_ns - packet.capture_ns);
}

void RunSampler::run(std::stop_token stop, const stream::Pipeline& pipeline) {
  try {
    // The header names the pipeline's threads, known once it exists.
    rows_ << kColumns;
    for (const std::string& name : pipeline.stats().stage_names()) rows_ << ",cpu_ms_" << name;
    rows_ << '\n';
    start_ns_ = last_ns_ = now_ns();
    last_cpu_ns_ = process_cpu_ns();
    last_thread_cpu_ = pipeline.progress().thread_cpu_ns;
    std::mutex mutex;
    std::condition_variable_any tick;
    std::unique_lock lock(mutex);
    const auto interval = std::chrono::duration<double>(interval_);
    while (!tick.wait_for(lock, stop, interval, [&] { return stop.stop_requested(); })) sample(pipeline);
    sample(pipeline);
    const std::filesystem::path png = prefix_.string() + ".png";
    if (!cv::imwrite(png.string(), timeline_chart(timeline_, title_)))
      throw OutputError(png.string() + ": cannot write the chart");
  } catch (...) {
    error_ = std::current_exception();
  }
}

void RunSampler::rethrow() const {
  if (error_) std::rethrow_exception(error_);
}

void RunSampler::sample(const stream::Pipeline& pipeline) {
  {
    std::lock_guard lock(mutex_);
    taken_.swap(recent_);
  }
  const int64_t now = now_ns(), cpu = process_cpu_ns();
  const stream::Progress p = pipeline.progress();
  stream::Series latency;
  for (const auto& [written, ns] : taken_) {
    latency.add(ns);
    frames_ << fmt::format("{:.3f},{:.3f}\n", static_cast<double>(written - start_ns_) / 1e9,
                           static_cast<double>(ns) / 1e6);
  }
  const stream::Percentiles l = latency.summary();
  TimelineRow row;
  row.seconds = static_cast<double>(now - start_ns_) / 1e9;
  row.offered = p.offered;
  row.written = p.written;
  row.dropped = p.dropped;
  row.rss_mb = static_cast<double>(stream::rss_bytes()) / (1 << 20);
  row.cpu_seconds = static_cast<double>(cpu) / 1e9;
  row.cpu_percent = now > last_ns_ ? 100.0 * static_cast<double>(cpu - last_cpu_ns_) / static_cast<double>(now - last_ns_) : 0;
  row.frames = static_cast<int64_t>(l.count);
  row.latency_p50_ms = l.p50;
  row.latency_p95_ms = l.p95;
  row.latency_max_ms = l.max;
  rows_ << fmt::format("{:.1f},{},{},{},{:.1f},{:.2f},{:.1f},{},{:.1f},{:.1f},{:.1f}", row.seconds, row.offered,
                       row.written, row.dropped, row.rss_mb, row.cpu_seconds, row.cpu_percent, row.frames,
                       row.latency_p50_ms, row.latency_p95_ms, row.latency_max_ms);
  // Each thread's CPU over the interval, per frame written in it: which stage a stall is in.
  for (size_t i = 0; i < p.thread_cpu_ns.size(); ++i) {
    const int64_t before = i < last_thread_cpu_.size() ? last_thread_cpu_[i] : 0;
    const double ms = static_cast<double>(p.thread_cpu_ns[i] - before) / 1e6;
    rows_ << fmt::format(",{:.2f}", row.frames > 0 ? ms / static_cast<double>(row.frames) : 0.0);
  }
  rows_ << '\n';
  last_thread_cpu_ = p.thread_cpu_ns;
  rows_.flush();
  frames_.flush();
  if (!rows_ || !frames_) throw OutputError(prefix_.string() + ".csv: cannot write the run's samples");
  timeline_.push_back(row);
  taken_.clear();
  last_ns_ = now;
  last_cpu_ns_ = cpu;
}

}  // namespace doppel::apps
