// End-to-end latency of several runs as one chart: a histogram per run over shared bins, overlaid
// (translucent fills under outlines), x in milliseconds, y in frames, with ticks, axis labels and
// a legend.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace doppel::apps {

struct LatencySamples {
  std::string label;       // for the legend
  std::vector<std::pair<double, int64_t>> ms;  // (milliseconds, frames written with it)
};

// A BGR chart of about 960 × 560 pixels. Runs without samples appear in the legend only.
cv::Mat3b latency_histogram(const std::vector<LatencySamples>& runs, const std::string& title);

}  // namespace doppel::apps
