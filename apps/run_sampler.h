// A long live run sampled as it goes (`bench-latency --sample-every`): every interval a row of
// PREFIX.csv (apps/timeline_chart.h's TimelineRow, then each pipeline thread's CPU ms per frame
// written in the interval, cpu_ms_<stage>), every frame's latency in PREFIX_frames.csv,
// and when the run ends the chart PREFIX.png. What a soak needs to show that memory, CPU and
// latency hold steady over an hour; it keeps nothing that grows with the run.
#pragma once

#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

#include "apps/timeline_chart.h"
#include "core/frame_packet.h"
#include "stream/pipeline.h"

namespace doppel::apps {

class RunSampler {
 public:
  // Creates the two CSV files (an OutputError naming the one it cannot write).
  RunSampler(std::filesystem::path prefix, std::string title, double interval_seconds);

  // The pipeline's on_written hook (the sink's thread).
  void written(const FramePacket& packet, int64_t written_ns);
  // Samples every interval until `stop`, then once more and draws the chart (its own thread). A
  // file it cannot write ends the sampling; rethrow() then throws that error.
  void run(std::stop_token stop, const stream::Pipeline& pipeline);
  void rethrow() const;

 private:
  void sample(const stream::Pipeline& pipeline);

  std::filesystem::path prefix_;
  std::string title_;
  double interval_;
  int64_t start_ns_ = 0, last_ns_ = 0, last_cpu_ns_ = 0;
  std::vector<int64_t> last_thread_cpu_;  // each pipeline thread's CPU at the last row
  std::ofstream rows_, frames_;
  std::vector<TimelineRow> timeline_;  // a row per interval: 360 in an hour at 10 s
  std::mutex mutex_;
  std::vector<std::pair<int64_t, int64_t>> recent_, taken_;  // (written, latency) since the last row
  std::exception_ptr error_;
};

}  // namespace doppel::apps
