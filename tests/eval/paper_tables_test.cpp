// A run's figures survive the trip through its JSON file (a Slurm task writes it, the merge reads
// it): the same tables, every figure to the last bit, the missing scores still missing.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "eval/paper_tables.h"

namespace doppel::eval {
namespace {

PairRun a_run() {
  PairRun r;
  r.motion = "boxing", r.source_actor = "bruno", r.target_actor = "alice", r.variant = "no_constraints";
  r.frames_in = 16, r.frames_out = 16;
  r.retarget.frames = 16, r.retarget.gaps = 1, r.retarget.lookahead = 15;
  // Listed out of the scorer's order: the JSON keys them by name, the merge puts them back.
  r.retarget.constraints.push_back({"file_2d", 7, 0.1, 0.2, 0.3, 0.4, 1.0 / 3.0, 2.5, 0.25, 0.75, 0.01, 0.02});
  r.retarget.constraints.push_back({"feet_3d", 40, 2.0, 3.0, 0.5, 0.9, 12.125, 20.0, 1.5, 3.25, 1.75, 4.0});
  r.retarget.velocity_correlation = 0.987654321, r.retarget.contacts = 3;
  r.retarget.foot_drift_cm = 0.4, r.retarget.foot_drift_cm_max = 1.2, r.retarget.joint_change_cm = 2.2;
  r.retarget.solve_ms = 5.5, r.retarget.solve_ms_p50 = 5, r.retarget.solve_ms_p95 = 9, r.retarget.solve_ms_max = 12;
  r.ssim = MetricSummary{0.9123456789012345, 0.91, 0.88, 0.95, 16};
  r.mse = MetricSummary{123.456, 120, 100, 150, 16};
  r.psnr = MetricSummary{std::numeric_limits<double>::infinity(), 30, 25, std::numeric_limits<double>::infinity(), 16};
  r.person_ssim = std::nullopt;
  r.person_mse = MetricSummary{400.25, 390, 300, 500, 16};
  r.seconds = 12.5;
  return r;
}

TEST(PaperTables, ARunReadBackFromItsJsonGivesTheSameFiguresAndTables) {
  const PairRun run = a_run();
  const PairRun back = PairRun::from_json(nlohmann::json::parse(run.to_json().dump()));
  EXPECT_EQ(back.to_json(), nlohmann::json::parse(run.to_json().dump()));
  EXPECT_EQ(back.retarget_px(), run.retarget_px());
  EXPECT_EQ(back.direct_px(), run.direct_px());
  ASSERT_EQ(back.retarget.constraints.size(), 2u);
  EXPECT_EQ(back.retarget.constraints[0].group, "feet_3d");
  EXPECT_EQ(back.retarget.constraints[1].group, "file_2d");
  EXPECT_FALSE(back.person_ssim);
  ASSERT_TRUE(back.psnr);
  EXPECT_TRUE(std::isnan(back.psnr->mean));  // written as null: not a number, so no average takes it
  EXPECT_EQ(back.ssim->mean, run.ssim->mean);
  PaperTables a, b;
  a.variants = b.variants = {"method", "no_constraints"};
  PairRun method = run;
  method.variant = "method";
  method.psnr->mean = method.psnr->max = 31.5;
  a.runs = {method, run};
  b.runs = {PairRun::from_json(method.to_json()), back};
  EXPECT_EQ(b.to_json(), a.to_json());
  EXPECT_EQ(b.markdown(), a.markdown()) << "the method's rows (Tables 2 and 4) and the ablation averages";
}

TEST(PaperTables, AFileThatIsNotARunsFiguresThrows) {
  EXPECT_THROW(PairRun::from_json(nlohmann::json::parse(R"({"motion": "walk"})")), nlohmann::json::exception);
}

}  // namespace
}  // namespace doppel::eval
