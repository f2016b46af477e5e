#include "eval/acceptance_window.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace doppel::eval {

int acceptance_window(int64_t pred_length, int64_t ref_length) {
  if (pred_length < 0 || ref_length < 0)
    throw UsageError("acceptance window: video lengths must be known (got " + std::to_string(pred_length) +
                     " and " + std::to_string(ref_length) + " frames)");
  return int(std::max<int64_t>(15, 2 * std::llabs(pred_length - ref_length)));
}

CandidateRange candidate_range(int64_t k, int window, int64_t ref_length) {
  if (window < 0) throw UsageError("acceptance window: width must be ≥ 0, not " + std::to_string(window));
  const int64_t half = window / 2;
  CandidateRange r{std::max<int64_t>(0, k - half), k + half};
  if (ref_length >= 0) r.last = std::min(r.last, ref_length - 1);
  return r;
}

}  // namespace doppel::eval
