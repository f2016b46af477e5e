#include "stream/stats.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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

// Beyond kExactSamples the samples are counted in bins: percentiles within 0.2 % of the exact
// nearest-rank ones, count, max and mean exact, and the distribution still sums to the count.
TEST(Series, ManySamplesAreSummarisedWithinTheBinWidth) {
  Series s;
  std::vector<int64_t> all;
  for (int64_t i = 0; i < 50'000; ++i) {
    const int64_t ns = 200'000 + (i * 7919) % 50'000 * 20'000 + i % 3;  // 0.2 ms to 1 s, shuffled
    s.add(ns);
    all.push_back(ns);
  }
  std::sort(all.begin(), all.end());
  const Percentiles p = s.summary();
  EXPECT_EQ(p.count, all.size());
  for (auto [q, got] : {std::pair{0.50, p.p50}, {0.95, p.p95}, {0.99, p.p99}}) {
    const double exact = static_cast<double>(all[static_cast<size_t>(std::ceil(q * all.size())) - 1]) / 1e6;
    EXPECT_NEAR(got, exact, 0.002 * exact) << "p" << 100 * q;
  }
  EXPECT_DOUBLE_EQ(p.max, static_cast<double>(all.back()) / 1e6);
  double sum = 0;
  for (int64_t v : all) sum += static_cast<double>(v);
  EXPECT_NEAR(p.mean, sum / all.size() / 1e6, 1e-9);
  int64_t counted = 0;
  double previous = -1;
  for (const auto& [ms, n] : s.distribution()) {
    EXPECT_GT(ms, previous);
    EXPECT_GE(ms, static_cast<double>(all.front()) / 1e6);
    EXPECT_LE(ms, static_cast<double>(all.back()) / 1e6);
    previous = ms;
    counted += n;
  }
  EXPECT_EQ(counted, 50'000);
  // Durations below 256 ns and the same few values over and over stay exact.
  Series small;
  for (int i = 0; i < 10'000; ++i) small.add(i % 2 ? 100 : 200);
  EXPECT_DOUBLE_EQ(small.summary().p50, 100e-6);
  EXPECT_DOUBLE_EQ(small.summary().p95, 200e-6);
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

TEST(RunStats, CountsFramesByStatusWithNoPersonApartFromTheFailures) {
  RunStats stats({"source", "sink"});
  const std::vector<PacketStatus> statuses{PacketStatus::ok,         PacketStatus::no_person,
                                           PacketStatus::no_person,  PacketStatus::pose_failed,
                                           PacketStatus::fit_failed, PacketStatus::fit_failed,
                                           PacketStatus::fit_failed, PacketStatus::render_failed};
  for (PacketStatus status : statuses) {
    FramePacket p;
    p.status = status;
    stats.record(p, 1);
  }
  EXPECT_EQ(stats.frames_failed(), 5);
  EXPECT_EQ(stats.frames_with(PacketStatus::no_person), 2);
  EXPECT_EQ(stats.frames_with(PacketStatus::fit_failed), 3);
  const auto j = stats.to_json();
  EXPECT_EQ(j["frames_failed"], 5);
  EXPECT_EQ(j["frames_by_status"],
            nlohmann::json(
                {{"no_person", 2}, {"pose_failed", 1}, {"fit_failed", 3}, {"render_failed", 1}}));
  EXPECT_THAT(
      stats.summary(),
      ::testing::HasSubstr(
          "8 out, 0 dropped, 2 with no person in view, 5 failed (1 pose_failed, 3 fit_failed, "
          "1 render_failed)"));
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
  // An hour at 30 fps, 25 frames behind, the last 25 flushed at once: as exact as a short run.
  RunStats hour({"source", "sink"});
  const int64_t frame = kMs * 100 / 3, frames = 108'000;
  for (int64_t i = 0; i < frames; ++i)
    record(hour, i * frame, i < frames - 25 ? (i + 25) * frame : frames * frame + i);
  EXPECT_NEAR(hour.steady_fps(), 30.0, 1e-6);
}

}  // namespace
}  // namespace doppel::stream
