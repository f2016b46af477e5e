// SIGINT and SIGTERM in each phase of `doppel run`, landed there for certain: DOPPEL_HOLD_AT holds
// the run at a phase until the signal has been handled (apps/interruptible_run.h), so no test
// races a sleep against the run.
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli.h"
#include "synthetic_target_file.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// `doppel run ARGS` held at `point`, sent `signal` there: its exit status, and its stderr.
Shell held_run(const std::string& args, const std::string& point, const std::string& signal, const TempDir& dir) {
  const std::string err = quote((dir / "run.err").string());
  return sh("DOPPEL_HOLD_AT=" + point + " $DOPPEL run " + args + " 2>" + err + " & pid=$!; " +
                "until grep -q 'held at " + point + "' " + err + "; do kill -0 $pid || break; sleep 0.02; done; " +
                "kill -" + signal + " $pid; wait $pid; status=$?; cat " + err + " >&2; exit $status",
            dir);
}

// Interrupted while the body model loads: the command ends before the target loads (this one
// is not a target at all: loading it would fail with exit 3) and writes no frame.
TEST(SignalPhases, SigintWhileTheModelsLoadEndsBeforeTheTarget) {
  TempDir dir;
  fs::create_directories(dir / "broken.doppel");
  const fs::path out = dir / "out.y4m";
  const Shell r = held_run("-i " + vtest() + " --frames 4 --target " + quote((dir / "broken.doppel").string()) +
                               " -o " + quote(out.string()),
                           "models", "INT", dir);
  EXPECT_EQ(r.status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("SIGINT: stopping before the stream starts"));
  EXPECT_TRUE(!fs::exists(out) || fs::file_size(out) == 0) << "frames were written";
}

// Terminated while the target loads: 143, and the stream never starts.
TEST(SignalPhases, SigtermWhileTheTargetLoadsEndsBeforeTheStream) {
  TempDir dir;
  const fs::path out = dir / "out.y4m", stats = dir / "stats.json", target = dir / "alice.doppel";
  write_synthetic_target(target, 64);
  const Shell r = held_run("-i " + vtest() + " --frames 4 --target " + quote(target.string()) + " -o " +
                               quote(out.string()) + " --stats-json " + quote(stats.string()),
                           "target", "TERM", dir);
  EXPECT_EQ(r.status, 143) << r.err;
  EXPECT_THAT(r.err, HasSubstr("SIGTERM: stopping before the stream starts"));
  EXPECT_TRUE(!fs::exists(out) || fs::file_size(out) == 0) << "frames were written";
  EXPECT_FALSE(fs::exists(stats));
}

// At the end of the input Fit's smoothing lookahead still holds the last frames. A SIGINT there
// (stream.on_interrupt = finish) lets them through: every frame read is written, the output is
// whole, and the run says it was interrupted.
TEST(SignalPhases, SigintDuringTheFlushWritesTheFramesTheLookaheadHeld) {
  TempDir dir;
  const fs::path out = dir / "out.y4m", stats = dir / "stats.json";
  const Shell r = held_run("-i " + vtest() + " --frames 12 --set run.fit=true --set fit.smoothing_lookahead=10 -o " +
                               quote(out.string()) + " --stats-json " + quote(stats.string()),
                           "flush", "INT", dir);
  EXPECT_EQ(r.status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("SIGINT: finishing frames in flight"));
  const nlohmann::json s = read_json(stats);
  EXPECT_EQ(s["end_reason"], "interrupted");
  EXPECT_EQ(s["frames_in"], 12);
  EXPECT_EQ(s["frames_out"], 12);
  EXPECT_EQ(s["dropped"], 0);
  EXPECT_EQ(counted_frames(quote(out.string()), dir), 12);
}

// With stream.on_interrupt = abandon the held frames are dropped, counted as abandoned, and what
// was written is still a whole y4m.
TEST(SignalPhases, AbandonDuringTheFlushCountsTheHeldFramesAndKeepsTheOutputWhole) {
  TempDir dir;
  const fs::path out = dir / "out.y4m", stats = dir / "stats.json";
  const Shell r = held_run("-i " + vtest() + " --frames 12 --set run.fit=true --set fit.smoothing_lookahead=10" +
                               " --set stream.on_interrupt=abandon -o " + quote(out.string()) + " --stats-json " +
                               quote(stats.string()),
                           "flush", "INT", dir);
  EXPECT_EQ(r.status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("SIGINT: abandoning frames in flight"));
  const nlohmann::json s = read_json(stats);
  const int written = s["frames_out"];
  EXPECT_EQ(s["frames_in"], 12);
  EXPECT_LE(written, 2);  // the lookahead held at least the last 10
  EXPECT_EQ(s["dropped"], 12 - written);
  EXPECT_EQ(s["drops"]["abandoned"], 12 - written) << s.dump();
  EXPECT_EQ(counted_frames(quote(out.string()), dir), written);
}

}  // namespace
}  // namespace doppel::testing
