#include "stream/stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace doppel::stream {
namespace {

TEST(Series, NearestRankPercentiles) {
  Series s;
  for (int i = 100; i >= 1; --i) s.add(int64_t{i} * 1'000'000);  // 1..100 ms, unsorted
  Percentiles p = s.summary();
  EXPECT_EQ(p.count, 100u);
  EXPECT_DOUBLE_EQ(p.p50, 50.0);
  EXPECT_DOUBLE_EQ(p.p95, 95.0);
  EXPECT_DOUBLE_EQ(p.p99, 99.0);
  EXPECT_DOUBLE_EQ(p.max, 100.0);
  EXPECT_DOUBLE_EQ(p.mean, 50.5);
  EXPECT_EQ(Series().summary().count, 0u);
}

TEST(RunStats, LatencyStagesAndHopsFromTimings) {
  RunStats stats({"source", "work", "sink"});
  FramePacket p;
  p.capture_ns = 1'000'000;
  p.timings = {{0, 1'000'000, 2'000'000}, {1, 2'500'000, 6'500'000}, {2, 7'000'000, 8'000'000}};
  stats.record(p, 8'000'000);
  stats.count_in(2);
  stats.drop("queue_full");
  stats.set_wall_time(0, 1'000'000'000);
  EXPECT_DOUBLE_EQ(stats.latency().p50, 7.0);
  EXPECT_DOUBLE_EQ(stats.stage(1).max, 4.0);
  EXPECT_DOUBLE_EQ(stats.hop(0).p50, 0.5);
  EXPECT_DOUBLE_EQ(stats.hop(1).p50, 0.5);
  EXPECT_EQ(stats.dropped(), 1);
  EXPECT_DOUBLE_EQ(stats.fps(), 1.0);
  auto j = stats.to_json();
  EXPECT_EQ(j["frames_in"], 2);
  EXPECT_EQ(j["frames_out"], 1);
  EXPECT_EQ(j["drops"]["queue_full"], 1);
  EXPECT_EQ(j["hops"][1]["from"], "work");
  EXPECT_THAT(stats.summary(), ::testing::HasSubstr("2 in, 1 out, 1 dropped (1 queue_full)"));
}

TEST(RunStats, SteadyFpsLeavesOutTheStartAndTheFlush) {
  constexpr int64_t kMs = 1'000'000;
  auto record = [](RunStats& stats, int64_t capture, int64_t written) {
    FramePacket p;
    p.capture_ns = capture;
    stats.record(p, written);
  };
  // Ten frames captured every 100 ms; seven written 300 ms later, the last three flushed at once.
  RunStats stats({"source", "sink"});
  for (int64_t i = 0; i < 10; ++i) record(stats, i * 100 * kMs, i < 7 ? (i * 100 + 300) * kMs : (950 + i) * kMs);
  stats.set_wall_time(0, 960 * kMs);
  EXPECT_NEAR(stats.steady_fps(), 10.0, 1e-9);  // the writes from 0.3 s to 0.9 s, the last capture
  EXPECT_NEAR(stats.fps(), 10 / 0.96, 1e-9);
  // A run shorter than its latency: every write comes after the last capture.
  RunStats late({"source", "sink"});
  for (int64_t i = 0; i < 3; ++i) record(late, i * 100 * kMs, (1000 + i * 500) * kMs);
  late.set_wall_time(0, 2000 * kMs);
  EXPECT_NEAR(late.steady_fps(), 1.5, 1e-9);
  RunStats one({"source", "sink"});
  record(one, 0, kMs);
  EXPECT_EQ(one.steady_fps(), 0.0);
}

}  // namespace
}  // namespace doppel::stream
