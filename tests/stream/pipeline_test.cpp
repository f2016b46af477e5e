#include "stream/pipeline.h"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/clock.h"
#include "fakes.h"
#include "stream/resources.h"
#include "testing.h"

namespace doppel::stream {
namespace {

using ::testing::HasSubstr;
using testing::CollectSink;
using testing::NumberedSource;

PipelineOptions options(size_t capacity, bool drop = false, std::string trace = "") {
  PipelineOptions o;
  o.queue_capacity = capacity;
  o.drop_when_full = drop;
  o.trace_path = std::move(trace);
  return o;
}

std::vector<int64_t> iota(int64_t n) {
  std::vector<int64_t> v(n);
  for (int64_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

TEST(Pipeline, BlockingSourceLosesNothingAndKeepsOrder) {
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<testing::MarkStage>("a"));
  stages.push_back(std::make_unique<testing::MarkStage>("b"));
  stages.push_back(std::make_unique<testing::MarkStage>("c"));
  // A slow sink forces every queue to fill: blocking must hold the source back, not drop.
  out->on_write = [](int64_t i) {
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  };
  Pipeline p(std::make_unique<NumberedSource>(1000), std::move(stages), std::move(sink),
             options(2));
  RunResult r = p.run();
  EXPECT_EQ(r.reason, EndReason::end_of_input);
  EXPECT_FALSE(r.error);
  EXPECT_EQ(out->numbers, iota(1000));
  EXPECT_EQ(p.stats().frames_in(), 1000);
  EXPECT_EQ(p.stats().frames_out(), 1000);
  EXPECT_EQ(p.stats().dropped(), 0);
  EXPECT_EQ(out->opened.width, 32);
  // Each of the five stages (source, a, b, c, sink) was timed for every frame.
  for (size_t s = 0; s < 5; ++s) EXPECT_EQ(p.stats().stage(s).count, 1000u) << s;
  for (size_t h = 0; h < 4; ++h) EXPECT_EQ(p.stats().hop(h).count, 1000u) << h;
  EXPECT_GE(out->closes, 1);
}

TEST(Pipeline, LookaheadStageHoldsBackAndFlushesAtTheEnd) {
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  auto stage = std::make_unique<testing::LookaheadStage>(7);
  auto* look = stage.get();
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::move(stage));
  Pipeline p(std::make_unique<NumberedSource>(100), std::move(stages), std::move(sink), {});
  p.run();
  EXPECT_EQ(out->numbers, iota(100));
  EXPECT_EQ(look->max_held, 8u);
  // The time a frame waited for its lookahead counts as time in that stage.
  EXPECT_EQ(p.stats().stage(1).count, 100u);
}

TEST(Pipeline, LiveSourceDropsWhenTheFirstQueueIsFull) {
  constexpr int64_t kFrames = 100;
  constexpr size_t kCapacity = 4;
  auto source = std::make_unique<NumberedSource>(kFrames, /*live=*/true);
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  testing::Gate sink_busy, source_done;
  // The sink takes frame 0 and stalls until the source has read everything: the queue then
  // holds exactly kCapacity frames and every later one must be dropped, none lost silently.
  source->before_read = [&](int64_t i) {
    if (i == 1) sink_busy.wait();
  };
  source->at_end = [&] { source_done.open(); };
  out->on_write = [&](int64_t i) {
    if (i == 0) {
      sink_busy.open();
      source_done.wait();
    }
  };
  Pipeline p(std::move(source), {}, std::move(sink),
             options(kCapacity, true));
  RunResult r = p.run();
  EXPECT_FALSE(r.error);
  EXPECT_EQ(p.stats().frames_in(), kFrames);
  EXPECT_EQ(p.stats().frames_out(), static_cast<int64_t>(kCapacity) + 1);
  EXPECT_EQ(p.stats().dropped(), kFrames - static_cast<int64_t>(kCapacity) - 1);
  EXPECT_EQ(p.stats().drops().at("queue_full"), kFrames - static_cast<int64_t>(kCapacity) - 1);
  EXPECT_EQ(out->numbers, iota(kCapacity + 1));
  const Progress progress = p.progress();
  EXPECT_EQ(progress.offered, kFrames);
  EXPECT_EQ(progress.dropped, p.stats().dropped());
  EXPECT_EQ(progress.written, p.stats().frames_out());
}

class PassStage : public MapStage {
 public:
  std::string name() const override { return "pass"; }
  void process(FramePacket&) override {}
};

// glibc keeps freed frames' pages in its heaps; a live run hands them back once a backlog has
// drained, so a transient overload does not leave the process larger for the rest of the run.
// The sanitizers' allocators hold freed memory on purpose (ASan's quarantine), so only a plain
// build can see it.
TEST(Pipeline, LiveRunHandsABacklogsMemoryBackOnceItHasDrained) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's allocator keeps freed memory";
#endif
  constexpr int64_t kFrames = 200, kBacklog = 60;
  constexpr size_t kCapacity = 8;
  constexpr double kFrameMb = 1920.0 * 1080 * 3 / (1 << 20);
  auto source = std::make_unique<NumberedSource>(kFrames, /*live=*/true, 1920, 1080);
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  testing::Gate backlogged;
  double backlog_mb = 0, last_mb = 0;
  // Each read also leaves a small block alive between the frames, as a real source's thread does
  // (packets, decoder state): the heap cannot shrink from its top, only hand back pages inside.
  std::vector<std::unique_ptr<char[]>> kept;
  kept.reserve(kFrames);
  // A long-running process has freed a frame-sized block before (the first frames it dropped or
  // wrote), and glibc has since taken frames from its heaps rather than from fresh mappings.
  { std::vector<char> once(static_cast<size_t>(2 * kFrameMb * (1 << 20)), 1); }
  // The sink stalls on frame 0 until both queues are full and frames are being dropped; then the
  // source slows to a camera's pace, so the stages catch up.
  source->before_read = [&](int64_t i) {
    kept.push_back(std::make_unique<char[]>(64));
    if (i == kBacklog) backlogged.open();
    if (i > kBacklog) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  };
  out->on_write = [&](int64_t i) {
    if (i == 0) {
      backlogged.wait();
      backlog_mb = static_cast<double>(rss_bytes()) / (1 << 20);
    }
    if (i == kFrames - 1) last_mb = static_cast<double>(rss_bytes()) / (1 << 20);
  };
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<PassStage>());
  Pipeline p(std::move(source), std::move(stages), std::move(sink), options(kCapacity, true));
  ASSERT_FALSE(p.run().error);
  ASSERT_GT(p.stats().drops().at("queue_full"), 0);
  ASSERT_EQ(out->numbers.back(), kFrames - 1);
  // The backlog held two full queues of frames; after it, a few frames are in flight at most.
  EXPECT_LT(last_mb, backlog_mb - kFrameMb * static_cast<double>(kCapacity)) << backlog_mb;
}

// A stage with a given contract that records the camera it was opened with.
class ContractStage : public MapStage {
 public:
  ContractStage(std::string name, StageContract contract)
      : name_(std::move(name)), contract_(std::move(contract)) {}
  std::string name() const override { return name_; }
  StageContract contract() const override { return contract_; }
  VideoInfo open(const VideoInfo& in) override {
    camera = in.camera;
    return in;
  }
  void process(FramePacket&) override {}
  std::optional<Camera> camera;

 private:
  std::string name_;
  StageContract contract_;
};

std::vector<std::unique_ptr<Stage>> chain(
    std::vector<std::pair<std::string, StageContract>> contracts) {
  std::vector<std::unique_ptr<Stage>> stages;
  for (auto& [name, contract] : contracts)
    stages.push_back(std::make_unique<ContractStage>(name, contract));
  return stages;
}

TEST(Pipeline, AChainInTheWrongOrderFailsWhenBuiltNamingTheStageAndWhatItLacks) {
  const StageContract fit{{PacketField::pose}, {PacketField::fit}, false};
  const StageContract retarget{{PacketField::fit}, {PacketField::target}, false};
  const StageContract detect{{}, {PacketField::pose}, false};
  int reads = 0;
  auto source = std::make_unique<NumberedSource>(10);
  source->before_read = [&](int64_t) { ++reads; };
  try {
    Pipeline p(std::move(source), chain({{"detect", detect}, {"retarget", retarget}, {"fit", fit}}),
               std::make_unique<CollectSink>(), {});
    FAIL() << "built";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("the retarget stage reads the fitted source body (Fit's), which no stage "
                          "before it writes"));
  }
  EXPECT_EQ(reads, 0);
  // In order, it runs.
  Pipeline p(std::make_unique<NumberedSource>(10),
             chain({{"detect", detect}, {"fit", fit}, {"retarget", retarget}}),
             std::make_unique<CollectSink>(), {});
  EXPECT_FALSE(p.run().error);
  EXPECT_EQ(p.stats().frames_out(), 10);
}

TEST(Pipeline, HandsTheRunsCameraToEveryStageAndRefusesAStageThatNeedsOneWithoutIt) {
  const StageContract needs{{}, {}, true};
  EXPECT_THAT(
      [&] {
        Pipeline p(std::make_unique<NumberedSource>(3), chain({{"fit", needs}}),
                   std::make_unique<CollectSink>(), {});
      },
      ::testing::ThrowsMessage<std::logic_error>(
          HasSubstr("the fit stage needs the source camera")));
  PipelineOptions o;
  o.camera = Camera::from_fov(32, 24, 50);
  auto stages = chain({{"a", {}}, {"b", needs}});
  std::vector<ContractStage*> seen;
  for (auto& s : stages) seen.push_back(static_cast<ContractStage*>(s.get()));
  Pipeline p(std::make_unique<NumberedSource>(3), std::move(stages),
             std::make_unique<CollectSink>(), o);
  ASSERT_FALSE(p.run().error);
  for (ContractStage* s : seen) {
    ASSERT_TRUE(s->camera) << s->name();
    EXPECT_DOUBLE_EQ(s->camera->fx, o.camera->fx);
  }
}

TEST(Pipeline, SourceErrorKeepsTheFramesBeforeIt) {
  auto source = std::make_unique<NumberedSource>(50);
  source->fail_at = 7;
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  Pipeline p(std::move(source), {}, std::move(sink), {});
  RunResult r = p.run();
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.reason, EndReason::error);
  EXPECT_EQ(r.error->code(), ExitCode::input);
  EXPECT_THAT(r.error->what(), HasSubstr("frame 7"));
  EXPECT_EQ(out->numbers, iota(7));
  EXPECT_GE(out->closes, 1);
}

TEST(Pipeline, FrameSizeChangeIsAnErrorNamingTheFrame) {
  auto source = std::make_unique<NumberedSource>(50);
  source->resize_at = 3;
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  Pipeline p(std::move(source), {}, std::move(sink), {});
  RunResult r = p.run();
  ASSERT_TRUE(r.error);
  EXPECT_THAT(r.error->what(), HasSubstr("frame size changed at frame 3: 32x24 -> 10x10"));
  EXPECT_EQ(out->numbers.size(), 3u);
}

class ThrowingSink : public CollectSink {
 public:
  explicit ThrowingSink(int64_t at, bool pipe) : at_(at), pipe_(pipe) {}
  void write(const cv::Mat& bgr) override {
    if (testing::frame_number(bgr) == at_) {
      if (pipe_) throw BrokenPipe("stdout: the reader closed the pipe");
      throw OutputError("out.png: disk full");
    }
    CollectSink::write(bgr);
  }

 private:
  int64_t at_;
  bool pipe_;
};

TEST(Pipeline, BrokenPipeStopsTheRunQuietly) {
  auto sink = std::make_unique<ThrowingSink>(20, true);
  Pipeline p(std::make_unique<NumberedSource>(100000), {}, std::move(sink), {});
  RunResult r = p.run();
  EXPECT_EQ(r.reason, EndReason::broken_pipe);
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.error->code(), ExitCode::broken_pipe);
  EXPECT_EQ(p.stats().frames_out(), 20);
  EXPECT_LT(p.stats().frames_in(), 100000);  // the source stopped instead of reading on
}

TEST(Pipeline, SinkErrorEndsTheRun) {
  auto sink = std::make_unique<ThrowingSink>(5, false);
  Pipeline p(std::make_unique<NumberedSource>(1000), {}, std::move(sink), {});
  RunResult r = p.run();
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.error->code(), ExitCode::output);
  EXPECT_THAT(r.error->what(), HasSubstr("disk full"));
}

class FailingStage : public MapStage {
 public:
  std::string name() const override { return "failing"; }
  void process(FramePacket& p) override {
    if (p.index == 10) throw std::runtime_error("solver exploded");
  }
};

TEST(Pipeline, StageExceptionEndsTheRunNamingTheStage) {
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<FailingStage>());
  Pipeline p(std::make_unique<NumberedSource>(1000), std::move(stages), std::make_unique<CollectSink>(), {});
  RunResult r = p.run();
  ASSERT_TRUE(r.error);
  EXPECT_THAT(r.error->what(), HasSubstr("failing: solver exploded"));
  EXPECT_LE(p.stats().frames_out(), 10);
}

// A stage error ends the run in every source mode: a blocking source's push gives up, a dropping
// or paced one (which never blocks) stops reading. The 11th frame to reach the second stage fails
// with an output error.
enum class SourceMode { blocking, drop, pace };

class ErrorStage : public MapStage {
 public:
  explicit ErrorStage(const std::atomic<int64_t>& reads) : reads_(reads) {}
  std::string name() const override { return "erring"; }
  void process(FramePacket&) override {
    if (++seen_ < 11) return;
    reads_at_error = reads_.load();
    throw OutputError("erring: cannot write the 11th frame");
  }
  std::atomic<int64_t> reads_at_error{-1};

 private:
  const std::atomic<int64_t>& reads_;
  int seen_ = 0;
};

class StageErrorInEveryMode : public ::testing::TestWithParam<SourceMode> {};

TEST_P(StageErrorInEveryMode, EndsTheRunWithTheStagesErrorAndReadsLittleMore) {
  constexpr size_t kCapacity = 4;
  // Unbounded in practice: paced at 1 kHz this input would play for 100 s.
  auto source = std::make_unique<NumberedSource>(100000, GetParam() != SourceMode::blocking);
  std::atomic<int64_t> reads{0};
  // A camera delivers a frame a millisecond at most: without a wait a dropping source would read
  // thousands in the microseconds the failing stage takes to report.
  const bool camera = GetParam() == SourceMode::drop;
  source->before_read = [&](int64_t) {
    if (camera) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++reads;
  };
  auto error_stage = std::make_unique<ErrorStage>(reads);
  auto* failing = error_stage.get();
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<PassStage>());
  stages.push_back(std::move(error_stage));
  const size_t hops = stages.size() + 1;
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  PipelineOptions o = options(kCapacity, GetParam() == SourceMode::drop);
  o.pace = GetParam() == SourceMode::pace;
  Pipeline p(std::move(source), std::move(stages), std::move(sink), o);
  const RunResult r = p.run();
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.reason, EndReason::error);
  EXPECT_EQ(r.error->code(), ExitCode::output);
  EXPECT_THAT(r.error->what(), HasSubstr("erring: cannot write the 11th frame"));
  ASSERT_GE(failing->reads_at_error.load(), 11);
  // After the error the source reads at most what the queues hold, plus the read under way.
  EXPECT_LE(reads.load() - failing->reads_at_error.load(), static_cast<int64_t>(kCapacity * hops) + 1);
  // What reached the output came in order, before the failing frame, and the output was closed.
  EXPECT_TRUE(std::is_sorted(out->numbers.begin(), out->numbers.end()));
  EXPECT_EQ(std::adjacent_find(out->numbers.begin(), out->numbers.end()), out->numbers.end());
  EXPECT_LE(out->numbers.size(), 10u);
  EXPECT_GE(out->closes, 1);
}

std::string mode_name(const ::testing::TestParamInfo<SourceMode>& info) {
  switch (info.param) {
    case SourceMode::blocking: return "blocking";
    case SourceMode::drop: return "drop";
    case SourceMode::pace: return "pace";
  }
  return "";
}

INSTANTIATE_TEST_SUITE_P(Pipeline, StageErrorInEveryMode,
                         ::testing::Values(SourceMode::blocking, SourceMode::drop, SourceMode::pace), mode_name);

// CPU and memory accounting against work of known size: a stage that spins until its own thread
// has used 2 ms of CPU per frame, and one that touches 64 MB once.
class BusyStage : public MapStage {
 public:
  std::string name() const override { return "busy"; }
  void process(FramePacket&) override {
    const int64_t until = thread_cpu_ns() + 2'000'000;
    while (thread_cpu_ns() < until) {
    }
  }
};

class HogStage : public MapStage {
 public:
  std::string name() const override { return "hog"; }
  void process(FramePacket& p) override {
    if (p.index != 3) return;
    std::vector<char> block(64 << 20, 1);  // every page written
    touched += block[block.size() / 2];
  }
  int touched = 0;
};

TEST(Pipeline, CountsCpuPerFrameAndPeakMemory) {
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<BusyStage>());
  stages.push_back(std::make_unique<HogStage>());
  const double before_mb = static_cast<double>(peak_rss_bytes()) / (1 << 20);
  Pipeline p(std::make_unique<NumberedSource>(20), std::move(stages), std::make_unique<CollectSink>(), {});
  ASSERT_FALSE(p.run().error);
  const RunStats& s = p.stats();
  ASSERT_EQ(s.stage_names().at(1), "busy");
  // At least the spin; the stage thread's queue handling adds little to it.
  EXPECT_GE(s.stage_cpu_ms_per_frame(1), 2.0);
  EXPECT_LT(s.stage_cpu_ms_per_frame(1), 3.0);
  EXPECT_GE(s.cpu_ms_per_frame(), s.stage_cpu_ms_per_frame(1) * 19 / 20);  // the first read starts the count
  // The 64 MB block was resident at once, whatever the process held before.
  EXPECT_GE(s.peak_rss_mb(), 64);
  EXPECT_GT(before_mb, 0);
  EXPECT_THAT(s.summary(), HasSubstr("ms per frame (all threads), peak RSS"));
  EXPECT_DOUBLE_EQ(s.to_json()["stages"][1]["cpu_ms_per_frame"].get<double>(), s.stage_cpu_ms_per_frame(1));
}

class SlowStage : public MapStage {
 public:
  std::string name() const override { return "slow"; }
  void process(FramePacket&) override { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }
};

// Runs a long input through a slow stage and requests `mode` when frame 20 is written.
struct StoppedRun {
  RunResult result;
  int64_t in = 0, out = 0, abandoned = 0;
  std::vector<int64_t> numbers;
  int closes = 0;
};
StoppedRun run_and_stop(StopMode mode, size_t capacity) {
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<SlowStage>());
  auto sink = std::make_unique<CollectSink>();
  auto* out = sink.get();
  Pipeline* pipeline = nullptr;
  out->on_write = [&](int64_t i) {
    if (i == 20) pipeline->request_stop(mode);
  };
  Pipeline p(std::make_unique<NumberedSource>(100000), std::move(stages), std::move(sink),
             options(capacity));
  pipeline = &p;
  StoppedRun r;
  r.result = p.run();
  r.in = p.stats().frames_in();
  r.out = p.stats().frames_out();
  if (auto it = p.stats().drops().find("abandoned"); it != p.stats().drops().end()) r.abandoned = it->second;
  r.numbers = out->numbers;
  r.closes = out->closes;
  return r;
}

TEST(Pipeline, FinishOnStopWritesEveryFrameThatWasRead) {
  StoppedRun r = run_and_stop(StopMode::finish, 4);
  EXPECT_EQ(r.result.reason, EndReason::interrupted);
  EXPECT_FALSE(r.result.error);
  EXPECT_EQ(r.in, r.out);
  EXPECT_EQ(r.abandoned, 0);
  EXPECT_GT(r.out, 20);
  EXPECT_EQ(r.numbers, iota(r.out));
}

TEST(Pipeline, AbandonOnStopDropsFramesInFlight) {
  StoppedRun r = run_and_stop(StopMode::abandon, 8);
  EXPECT_EQ(r.result.reason, EndReason::interrupted);
  EXPECT_LT(r.out, r.in);  // the queued ones were dropped, and counted
  EXPECT_EQ(r.in, r.out + r.abandoned);
  EXPECT_LE(r.out, 22);
  EXPECT_GE(r.closes, 1);  // the output is still finished properly
}

TEST(Pipeline, TraceHasOneSlicePerFramePerStage) {
  testing::TempDir dir;
  auto path = (dir / "trace.json").string();
  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(std::make_unique<testing::MarkStage>("mark"));
  Pipeline p(std::make_unique<NumberedSource>(30), std::move(stages), std::make_unique<CollectSink>(),
             options(4, false, path));
  p.run();
  std::ifstream in(path);
  auto j = nlohmann::json::parse(in);
  int slices = 0;
  std::set<std::string> names;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] == "X") {
      ++slices;
      EXPECT_GE(e["dur"].get<double>(), 0.0);
      EXPECT_GE(e["ts"].get<double>(), 0.0);
    }
    if (e["ph"] == "M" && e["name"] == "thread_name") names.insert(e["args"]["name"].get<std::string>());
  }
  EXPECT_EQ(slices, 30 * 3);
  EXPECT_EQ(names, (std::set<std::string>{"source", "mark", "sink"}));
}

}  // namespace
}  // namespace doppel::stream

namespace doppel::stream {
namespace {

TEST(Pipeline, MaxFramesStopsReadingCleanly) {
  auto sink = std::make_unique<testing::CollectSink>();
  auto* out = sink.get();
  PipelineOptions o;
  o.max_frames = 25;
  Pipeline p(std::make_unique<testing::NumberedSource>(1000), {}, std::move(sink), o);
  RunResult r = p.run();
  EXPECT_EQ(r.reason, EndReason::end_of_input);
  EXPECT_EQ(out->numbers.size(), 25u);
  EXPECT_EQ(p.stats().frames_in(), 25);
}

}  // namespace
}  // namespace doppel::stream
