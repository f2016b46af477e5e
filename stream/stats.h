// What a run measured: frame counts, drops by reason, end-to-end latency, time per stage and
// per queue hop. Filled by the sink thread only; read after the run.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/frame_packet.h"

namespace doppel::stream {

struct Percentiles {
  double p50 = 0, p95 = 0, p99 = 0, max = 0, mean = 0;  // milliseconds
  size_t count = 0;
};

// Durations in nanoseconds; summarised in milliseconds. Every sample is kept up to kExactSamples
// (two minutes and more at 30 fps: tests, file runs and short live runs are summarised exactly);
// beyond that they are counted in bins 1/256 of a doubling wide, so that an hour-long live run's
// memory stays flat. Percentiles are then within 0.2 % of the nearest-rank sample (its bin's middle,
// kept inside the smallest and largest seen); count, mean and max stay exact.
class Series {
 public:
  static constexpr size_t kExactSamples = 4096;

  void add(int64_t ns);
  Percentiles summary() const;
  size_t size() const { return count_; }
  // The samples as (milliseconds, how many) in ascending order: each one while exact, then each
  // non-empty bin's middle.
  std::vector<std::pair<double, int64_t>> distribution() const;

 private:
  // The bin of a duration and the middle of a bin, in nanoseconds.
  static size_t bin_of(int64_t ns);
  static double middle_of(size_t bin);

  std::vector<int64_t> samples_;  // while exact
  std::vector<int64_t> bins_;     // counts, once beyond kExactSamples
  size_t count_ = 0;
  int64_t sum_ = 0, min_ = 0, max_ = 0;
};

class RunStats {
 public:
  explicit RunStats(std::vector<std::string> stage_names);

  // Accounts one packet that reached the output, with every stage's timing filled in.
  void record(const FramePacket& packet, int64_t written_ns);
  void count_in(int64_t n = 1) { frames_in_ += n; }
  void drop(const std::string& reason, int64_t n = 1);

  void set_wall_time(int64_t start_ns, int64_t end_ns) { wall_ns_ = end_ns - start_ns; }
  // The process's CPU time from the first frame read to the last written, each stage thread's own
  // CPU time (source, stages, sink; the work of thread pools a stage hands work to is not in it),
  // and the run's peak resident memory.
  void set_cpu(int64_t process_ns, std::vector<int64_t> stage_ns) {
    cpu_ns_ = process_ns;
    stage_cpu_ns_ = std::move(stage_ns);
  }
  void set_peak_rss(int64_t bytes) { peak_rss_ = bytes; }

  int64_t frames_in() const { return frames_in_; }
  int64_t frames_out() const { return frames_out_; }
  // Frames written whose status is a failure (pose_failed, fit_failed, render_failed), and the
  // count of each status but ok by core/frame_packet.h's name (no_person apart: not a failure).
  int64_t frames_failed() const { return frames_failed_; }
  int64_t frames_with(PacketStatus status) const { return by_status_[static_cast<size_t>(status)]; }
  int64_t dropped() const;
  const std::map<std::string, int64_t>& drops() const { return drops_; }
  double fps() const;
  // Frames written per second while the input was still coming in: from the first write to the
  // capture of the last frame written, so that neither the start (stages filling their lookahead)
  // nor the end (flushing it at once) counts. With fewer than two writes in that span (a run
  // shorter than its latency), fps() instead; 0 with fewer than two frames written.
  double steady_fps() const;
  Percentiles latency() const { return latency_.summary(); }
  const Series& latency_series() const { return latency_; }
  Percentiles stage(size_t i) const { return stages_.at(i).summary(); }
  Percentiles hop(size_t i) const { return hops_.at(i).summary(); }
  const std::vector<std::string>& stage_names() const { return names_; }
  // CPU milliseconds per frame written: the whole process's, and stage i's own thread's.
  double cpu_ms_per_frame() const;
  double stage_cpu_ms_per_frame(size_t i) const;
  double peak_rss_mb() const { return static_cast<double>(peak_rss_) / (1 << 20); }

  // The human summary printed on stderr at the end of a run.
  std::string summary() const;
  nlohmann::json to_json() const;

 private:
  std::vector<std::string> names_;
  int64_t frames_in_ = 0, frames_out_ = 0, frames_failed_ = 0, wall_ns_ = 0;
  std::array<int64_t, kPacketStatuses> by_status_{};
  int64_t cpu_ns_ = 0, peak_rss_ = 0;
  std::vector<int64_t> stage_cpu_ns_;
  // Steady-clock times of the first write and of the last kRecentWrites (a ring, oldest at
  // `recent_next_` once full): enough for steady_fps() while fewer frames than that are in flight.
  static constexpr size_t kRecentWrites = 4096;
  int64_t first_written_ns_ = 0;
  std::vector<int64_t> recent_written_ns_;
  size_t recent_next_ = 0;
  int64_t last_capture_ns_ = 0;      // of the last frame written
  std::map<std::string, int64_t> drops_;
  Series latency_;
  std::vector<Series> stages_;  // time inside each stage
  std::vector<Series> hops_;    // hop i: stage i handed on → stage i+1 received
};

}  // namespace doppel::stream
