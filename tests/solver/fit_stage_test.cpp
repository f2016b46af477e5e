// The Fit stage as the pipeline runs it: packets in, packets out, per-frame failures recorded.
#include "solver/fit_stage.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/config.h"
#include "core/error.h"
#include "fit_stage_run.h"

namespace doppel::solver {
namespace {

using ::testing::HasSubstr;

using doppel::testing::body_model;

TEST_F(FitStageTest, HoldsThroughShortGapsAndLosesThePersonAfterLongOnes) {
  FitStageOptions options;
  options.hold_seconds = 0.2;  // 6 frames at 30 fps
  const auto out = run(options, [](int k, PoseLandmarks& l) {
    if ((k >= 10 && k < 13) || (k >= 30 && k < 45)) l.present = false;
  });
  ASSERT_EQ(out.size(), truth_.size());
  for (size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k]->index, static_cast<int64_t>(k));
    const BodyFit& f = *out[k]->fit;
    if (k >= 10 && k < 13) {
      EXPECT_EQ(f.status, FitStatus::held) << k;
      EXPECT_EQ(f.pose, out[9]->fit->pose) << k;
      EXPECT_EQ(f.message, "no person in view");
    } else if (k >= 30 && k < 45) {
      // Last good frame 29 at 0.967 s: frames up to 0.2 s later are held, the rest lost.
      EXPECT_EQ(f.status, k / 30.0 - 29 / 30.0 <= 0.2 ? FitStatus::held : FitStatus::lost) << k;
      if (f.status == FitStatus::lost) {
        EXPECT_EQ(f.pose.size(), 0);
      }
    } else {
      EXPECT_EQ(f.status, FitStatus::fitted) << k;
    }
  }
}

TEST_F(FitStageTest, AbsurdLandmarksAreIgnoredNotFatal) {
  const auto out = run({}, [](int k, PoseLandmarks& l) {
    if (k == 20) {
      for (auto& p : l.landmarks) p.x = NAN;  // every landmark unusable: held
    } else if (k == 21) {
      l.landmarks[15].x = 1e9f;  // one wrist far off the image: dropped, the rest fit
      l.world[16] = {1e6f, 0, 0};
    }
  });
  ASSERT_EQ(out.size(), truth_.size());
  EXPECT_EQ(out[20]->fit->status, FitStatus::held);
  EXPECT_THAT(out[20]->fit->message, HasSubstr("usable landmarks")) << out[20]->fit->message;
  EXPECT_EQ(out[21]->fit->status, FitStatus::fitted);
  EXPECT_LT(out[21]->fit->reprojection_px, 5.0);
  for (const auto& p : out) EXPECT_TRUE(p->fit->pose.size() == 0 || p->fit->pose.allFinite());
}

// The consensus closes after 0.5 s (frame 15) and is solved beside the stream for the 5 frames
// after: the shape freezes on frame 20 in every run, and is the shape solved on frame 15 itself.
TEST_F(FitStageTest, TheSolveBesideTheStreamFindsTheShapeSolvedInLine) {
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

// A given shape is used from the first frame and never changes.
TEST_F(FitStageTest, AGivenShapeIsUsedFromTheFirstFrame) {
  FitStageOptions options;
  options.shape_seconds = 0.5;
  options.shape = body_model().shapes().defaults();
  (*options.shape)[3] = 0.8;
  const auto given = run(options, [](int, PoseLandmarks&) {}, 22);
  ASSERT_EQ(given.size(), 22u);
  for (const auto& p : given) {
    EXPECT_TRUE(p->fit->shape_frozen);
    EXPECT_EQ(p->fit->shape, *options.shape);
  }
}

// The landmarks say the actor is of the default shape; a given stature keeps their proportions
// at its own size, from the first frame (before the consensus) to the frozen shape.
TEST_F(FitStageTest, AGivenStatureIsTheShapesStatureThroughout) {
  FitStageOptions options;
  options.shape_seconds = 1.0;
  options.shape_solve_seconds = 0.5;  // frozen from frame 45
  options.stature = actor_.stature + 0.12;
  const auto out = run(options, [](int, PoseLandmarks&) {});
  ASSERT_TRUE(shape_frozen_);
  for (size_t k : {size_t{0}, size_t{29}, out.size() - 1}) {
    ASSERT_TRUE(out[k]->fit);
    EXPECT_NEAR(body_model().shape(out[k]->fit->shape).stature, *options.stature, 0.01) << "frame " << k;
  }
}

TEST(FitStageOptions, AStatureWithAShapeOrBeyondTheModelIsAClearError) {
  Config both = Config::defaults();
  both.set("fit.stature=1.8");
  both.set("fit.shape=height=0.5");
  EXPECT_THROW(fit_stage_options(both, body_model()), UsageError);
  Config tall = Config::defaults();
  tall.set("fit.stature=2.9");
  try {
    fit_stage_options(tall, body_model());
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("2.90 m")) << e.what();
  }
  Config given = Config::defaults();
  given.set("fit.stature=1.8");
  EXPECT_EQ(fit_stage_options(given, body_model()).stature, 1.8);
  EXPECT_FALSE(fit_stage_options(Config::defaults(), body_model()).stature);
}

}  // namespace
}  // namespace doppel::solver
