// A long run over time, sampled every few seconds (bench-latency --sample-every): what each
// sample holds, and the chart of resident memory and latency it makes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace doppel::apps {

struct TimelineRow {
  double seconds = 0;  // since the run started
  int64_t offered = 0, written = 0, dropped = 0;  // frames so far
  double rss_mb = 0;       // the process's resident memory now
  double cpu_seconds = 0;  // the process's CPU time so far (user + system)
  double cpu_percent = 0;  // over the interval, of one core
  int64_t frames = 0;      // written in the interval
  double latency_p50_ms = 0, latency_p95_ms = 0, latency_max_ms = 0;  // of those frames; 0 if none
};

// A BGR chart of about 960 × 720 pixels: resident memory above, latency (p50, p95) below, over
// the run's seconds.
cv::Mat3b timeline_chart(const std::vector<TimelineRow>& rows, const std::string& title);

}  // namespace doppel::apps
