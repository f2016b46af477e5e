// The source shape consensus refusing a stature no body of the model reaches (the studies over
// random shapes are shape_consensus_study_test.cpp).
#include "solver/shape_consensus.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "body/shape_fit.h"
#include "core/error.h"
#include "body/model.h"

namespace doppel::solver {
namespace {

using doppel::testing::body_model;

TEST(ShapeConsensus, AStatureNoShapeReachesIsAClearError) {
  try {
    body::shape_of_stature(body_model(), 2.9);
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("2.90 m"));
  }
  EXPECT_NEAR(body_model().shape(body::shape_of_stature(body_model(), 1.62)).stature, 1.62, 0.01);
}

}  // namespace
}  // namespace doppel::solver
