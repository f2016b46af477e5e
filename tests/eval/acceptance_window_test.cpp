// The window of acceptance: the paper's width rule and the reference frames each prediction frame
// may match, at both ends of the reference and for w = 0.
#include "eval/acceptance_window.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace doppel::eval {
namespace {

TEST(AcceptanceWindow, WidthIsFifteenOrTwiceTheLengthDifference) {
  EXPECT_EQ(acceptance_window(219, 219), 15);
  EXPECT_EQ(acceptance_window(100, 80), 40);
  EXPECT_EQ(acceptance_window(80, 100), 40);
  EXPECT_EQ(acceptance_window(10, 17), 15);  // 2·7 = 14 < 15
  EXPECT_EQ(acceptance_window(10, 18), 16);
  EXPECT_EQ(acceptance_window(0, 0), 15);
  EXPECT_THROW(acceptance_window(-1, 10), UsageError);
}

TEST(AcceptanceWindow, CandidatesAreCentredAndClippedToTheReference) {
  // w = 15: seven frames either side.
  auto r = candidate_range(50, 15, 100);
  EXPECT_EQ(r.first, 43);
  EXPECT_EQ(r.last, 57);
  EXPECT_EQ(r.size(), 15);
  r = candidate_range(0, 15, 100);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, 7);
  r = candidate_range(3, 15, 100);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, 10);
  r = candidate_range(98, 15, 100);
  EXPECT_EQ(r.first, 91);
  EXPECT_EQ(r.last, 99);
  // w = 40 (100 vs 80): twenty either side, 41 frames.
  r = candidate_range(50, 40, 80);
  EXPECT_EQ(r.first, 30);
  EXPECT_EQ(r.last, 70);
  EXPECT_EQ(r.size(), 41);
  r = candidate_range(99, 40, 80);  // the prediction's last frame still reaches the reference's end
  EXPECT_EQ(r.first, 79);
  EXPECT_EQ(r.last, 79);
  EXPECT_TRUE(candidate_range(100, 40, 80).empty());
  // A reference of unknown length clips only at its start.
  r = candidate_range(98, 15, -1);
  EXPECT_EQ(r.first, 91);
  EXPECT_EQ(r.last, 105);
}

TEST(AcceptanceWindow, WidthZeroIsFrameToFrame) {
  auto r = candidate_range(5, 0, 10);
  EXPECT_EQ(r.first, 5);
  EXPECT_EQ(r.last, 5);
  EXPECT_TRUE(candidate_range(10, 0, 10).empty());  // past the shorter reference: unmatched
  EXPECT_EQ(candidate_range(0, 0, 1).size(), 1);
  // w = 1 has no frame either side either.
  EXPECT_EQ(candidate_range(5, 1, 10).size(), 1);
  EXPECT_EQ(candidate_range(5, 2, 10).size(), 3);
  EXPECT_THROW(candidate_range(5, -1, 10), UsageError);
}

}  // namespace
}  // namespace doppel::eval
