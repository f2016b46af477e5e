#include "eval/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace doppel::eval {

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double max(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

void Correlation::add(double a, double b) {
  n_ += 1;
  const double da = a - mean_a_;
  mean_a_ += da / n_;
  const double db = b - mean_b_;
  mean_b_ += db / n_;
  m_aa_ += da * (a - mean_a_);
  m_bb_ += db * (b - mean_b_);
  m_ab_ += da * (b - mean_b_);
}

double Correlation::correlation() const {
  return n_ > 1 && m_aa_ > 0 && m_bb_ > 0 ? m_ab_ / std::sqrt(m_aa_ * m_bb_) : 0;
}

}  // namespace doppel::eval
