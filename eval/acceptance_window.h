// The paper's window of acceptance: a synthesised frame is scored against the reference frames
// near it in time, not only the one with its index, because a retargeted motion may run a few
// frames early or late.
#pragma once

#include <cstdint>

namespace doppel::eval {

// w(V1, V2) = max(15, 2·|len(V1) − len(V2)|), the paper's width for two videos of known lengths.
int acceptance_window(int64_t pred_length, int64_t ref_length);

// The reference frames [first, last] a prediction frame is compared with; empty when first > last.
struct CandidateRange {
  int64_t first = 0;
  int64_t last = -1;
  bool empty() const { return first > last; }
  int64_t size() const { return empty() ? 0 : last - first + 1; }
};

// For prediction frame k and window w: [k − ⌊w/2⌋, k + ⌊w/2⌋] clipped to the reference's frames
// (w = 0: frame k alone). `ref_length` < 0 means not known yet (a stream): only the start clips.
CandidateRange candidate_range(int64_t k, int window, int64_t ref_length);

}  // namespace doppel::eval
