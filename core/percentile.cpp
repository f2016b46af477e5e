#include "core/percentile.h"

#include <algorithm>
#include <cmath>

namespace doppel {

int64_t nearest_rank(double q, int64_t n) {
  if (n <= 0) return 0;
  const double k = std::ceil(q * static_cast<double>(n));
  return static_cast<int64_t>(std::clamp(k, 1.0, static_cast<double>(n)));
}

double percentile(const std::vector<double>& sorted, double q) {
  const int64_t k = nearest_rank(q, static_cast<int64_t>(sorted.size()));
  return k == 0 ? 0 : sorted[static_cast<size_t>(k - 1)];
}

double percentile(const std::vector<std::pair<double, int64_t>>& distribution, double q) {
  int64_t n = 0;
  for (const auto& entry : distribution) n += entry.second;
  const int64_t k = nearest_rank(q, n);
  if (k == 0) return 0;
  int64_t seen = 0;
  for (const auto& [value, count] : distribution)
    if ((seen += count) >= k) return value;
  return distribution.back().first;
}

}  // namespace doppel
