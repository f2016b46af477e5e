// End-to-end: `doppel eval-fit` on real motion capture.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;

TEST(EvalFitCli, ReportsTheFitOfANoisyWalk) {
  TempDir dir;
  const std::string walk = quote(shared("assets/mocap/cmu_02_02_walk.bvh").string());
  const Shell r = sh("$DOPPEL eval-fit --motion " + walk +
                         " --shape height=0.7,weight=0.3 --noise-px 2 --noise-world-cm 3 --dropout 0.05 --yaw 30"
                         " --set fit.shape_seconds=1.5 --set fit.shape_solve_seconds=0.5 --report " + quote((dir / "r.json").string()),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("MPJPE"));
  std::ifstream in(dir / "r.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  // The 2.5 s take at 30 fps.
  EXPECT_EQ(j["frames"], 75);
  EXPECT_EQ(j["fitted"], 75);
  // The first 1.5 s and the 0.5 s its consensus is solved in are fitted on the default body,
  // 30 cm shorter than this actor: only once the consensus shape is frozen must the fit be good.
  EXPECT_EQ(j["shape_frozen"]["frames"], 15);
  EXPECT_LT(j["shape_frozen"]["mpjpe_cm"].get<double>(), 3.0);
  EXPECT_LT(j["shape_frozen"]["root_depth_error_pct"].get<double>(), 5.0);
  EXPECT_LT(j["jitter_m_per_s2"]["regularised"].get<double>(), j["jitter_m_per_s2"]["fitted"].get<double>() / 3);
  EXPECT_NEAR(j["shape"]["stature_found_m"].get<double>(), j["shape"]["stature_true_m"].get<double>(), 0.06);
  EXPECT_EQ(j["noise"]["pixels"], 2.0);
  EXPECT_GT(j["fit_ms_per_frame"]["p50"].get<double>(), 0.0);
}

TEST(EvalFitCli, BadInputIsAClearError) {
  TempDir dir;
  Shell r = sh("$DOPPEL eval-fit --motion " + quote((dir / "none.bvh").string()), dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.bvh"));
  const std::string walk = quote(shared("assets/mocap/cmu_02_02_walk.bvh").string());
  r = sh("$DOPPEL eval-fit --motion " + walk + " --shape heigth=0.5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("heigth"));
  r = sh("$DOPPEL eval-fit --motion " + walk + " --dropout 1.5", dir);
  EXPECT_EQ(r.status, 2);
}

}  // namespace
}  // namespace doppel::testing
