// The shape consensus solved beside the stream, on a thread of its own: ThreadSanitizer runs this
// (briefly: every access of a solve is checked).
#include <gtest/gtest.h>

#include "fit_stage_run.h"

namespace doppel::solver {
namespace {

// The consensus closes after 0.2 s (frame 6) and is solved on its own thread for the 3 frames
// after: the shape freezes on frame 9, to the consensus's shape. (That it is the shape solved in
// line, on frame 6 itself, FitStageTest.TheSolveBesideTheStreamFindsTheShapeSolvedInLine checks.)
TEST_F(FitStageTest, FreezesOnAFixedFrameWithTheSolveOnItsOwnThread) {
  FitStageOptions options;
  options.shape_seconds = 0.2;
  options.shape_solve_seconds = 3.0 / 30;
  const auto out = run(options, [](int, PoseLandmarks&) {}, 10);
  EXPECT_TRUE(shape_frozen_);
  for (size_t k = 0; k < out.size(); ++k) EXPECT_EQ(out[k]->fit->shape_frozen, k >= 9) << k;
  EXPECT_NE(out.back()->fit->shape, out.front()->fit->shape);
}

}  // namespace
}  // namespace doppel::solver
