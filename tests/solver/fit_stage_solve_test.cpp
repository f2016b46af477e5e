// The shape consensus solved beside the stream, on a thread of its own (ThreadSanitizer runs this).
#include <gtest/gtest.h>

#include "fit_stage_run.h"

namespace doppel::solver {
namespace {

// The consensus closes after 0.5 s (frame 15) and is solved beside the stream for the 5 frames
// after: the shape freezes on frame 20 in every run, and is the shape solved on frame 15 itself.
TEST_F(FitStageTest, FreezesTheShapeAfterTheConsensusWindow) {
  FitStageOptions options;
  EXPECT_EQ(options.shape_solve_seconds, 1.0);  // the default: 30 frames at 30 fps
  options.shape_seconds = 0.5;
  options.shape_solve_seconds = 5.0 / 30;
  const auto beside = run(options, [](int, PoseLandmarks&) {}, 22);
  EXPECT_TRUE(shape_frozen_);
  for (size_t k = 0; k < beside.size(); ++k) EXPECT_EQ(beside[k]->fit->shape_frozen, k >= 20) << k;
  options.shape_solve_seconds = 0;
  const auto out = run(options, [](int, PoseLandmarks&) {}, 22);
  EXPECT_TRUE(shape_frozen_);
  for (size_t k = 0; k < out.size(); ++k) EXPECT_EQ(out[k]->fit->shape_frozen, k >= 15) << k;
  EXPECT_EQ(beside.back()->fit->shape, out.back()->fit->shape);
  EXPECT_NE(out.back()->fit->shape, out.front()->fit->shape);
}

}  // namespace
}  // namespace doppel::solver
