// Summary figures of samples, as every report here gives them (percentiles: core/percentile.h).
#pragma once

#include <vector>

namespace doppel::eval {

double mean(const std::vector<double>& v);  // 0 for no samples
double max(const std::vector<double>& v);   // 0 for no samples

// Pearson's correlation of paired samples, accumulated one pair at a time (Welford's co-moments,
// so long streams keep their precision).
class Correlation {
 public:
  void add(double a, double b);
  double correlation() const;  // 0 for fewer than two pairs or a constant series

 private:
  double n_ = 0, mean_a_ = 0, mean_b_ = 0, m_aa_ = 0, m_bb_ = 0, m_ab_ = 0;
};

}  // namespace doppel::eval
