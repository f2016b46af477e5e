// Nearest-rank percentiles, as every report here gives them: the q-quantile of n samples is the
// k-th smallest, k = ceil(q·n) clamped to [1, n], so that the value reported is one observed (or,
// of binned samples, its bin's) and q = 0 and q = 1 give the smallest and the largest.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace doppel {

// The 1-based rank k; 0 when there are no samples.
int64_t nearest_rank(double q, int64_t n);

// The value at rank k of samples in ascending order; 0 when there are none.
double percentile(const std::vector<double>& sorted, double q);
// Likewise of a distribution in ascending order: (value, how many samples have it).
double percentile(const std::vector<std::pair<double, int64_t>>& distribution, double q);

}  // namespace doppel
