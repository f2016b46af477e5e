// The shape consensus solved beside the stream, on a thread of its own (ThreadSanitizer runs this).
#include <gtest/gtest.h>

#include "fit_stage_run.h"

namespace doppel::solver {
namespace {

using doppel::testing::body_model;

// The consensus closes after 0.5 s (frame 15) and is solved beside the stream for the 15 frames
// after: the shape freezes on frame 30 in every run, and is the shape solved on frame 15 itself.
TEST_F(FitStageTest, FreezesTheShapeAfterTheConsensusWindow) {
  FitStageOptions options;
  options.shape_seconds = 0.5;
  ASSERT_EQ(options.shape_solve_frames, 15);
  const auto beside = run(options, [](int, PoseLandmarks&) {}, 32);
  EXPECT_TRUE(shape_frozen_);
  for (size_t k = 0; k < beside.size(); ++k) EXPECT_EQ(beside[k]->fit->shape_frozen, k >= 30) << k;
  options.shape_solve_frames = 0;
  const auto out = run(options, [](int, PoseLandmarks&) {}, 32);
  EXPECT_TRUE(shape_frozen_);
  for (size_t k = 0; k < out.size(); ++k) EXPECT_EQ(out[k]->fit->shape_frozen, k >= 15) << k;
  EXPECT_EQ(beside.back()->fit->shape, out.back()->fit->shape);
  EXPECT_NE(out.back()->fit->shape, out.front()->fit->shape);
  // A given shape is used from the first frame and never changes.
  options.shape = body_model().shapes().defaults();
  (*options.shape)[3] = 0.8;
  const auto given = run(options, [](int, PoseLandmarks&) {}, 32);
  for (const auto& p : given) {
    EXPECT_TRUE(p->fit->shape_frozen);
    EXPECT_EQ(p->fit->shape, *options.shape);
  }
}

}  // namespace
}  // namespace doppel::solver
