// What every command that runs a pipeline shares: SIGINT/SIGTERM become stop requests
// (stream.on_interrupt), and the run's end becomes the command's exit.
#pragma once

#include <atomic>
#include <string>
#include <string_view>

#include "core/config.h"
#include "stream/pipeline.h"
#include "stream/signals.h"

namespace doppel::apps {

class InterruptibleRun {
 public:
  // Construct before opening the source: every thread started later inherits the blocked
  // signal mask. Throws UsageError for a bad stream.on_interrupt.
  explicit InterruptibleRun(const Config& config);
  // For io::open_source: a blocking read gives up once a stop signal arrived.
  const std::atomic<bool>* cancel() const { return &cancel_; }
  // Runs the pipeline; a signal received before or during the run stops it.
  stream::RunResult run(stream::Pipeline& pipeline);
  // A phase of the command a test can hold it in, so that a signal lands there for certain: when
  // DOPPEL_HOLD_AT names `point`, says "doppel: held at POINT" on stderr and waits until a stop
  // signal has been handled. `doppel run`'s points: `models` (before the body model loads),
  // `target` (before the target loads), `flush` (the pipeline's on_input_end).
  void hold(std::string_view point);
  // Before the stream starts: throws Exit 130/143 if a stop signal has arrived (nothing was read,
  // so there is nothing to finish).
  void stop_if_interrupted() const;
  // Throws what the command must exit with: the error (saying how many frames were written),
  // BrokenPipe, or Exit 130/143 after a signal. Returns for a clean end of input.
  void finish(const stream::RunResult& result, const stream::RunStats& stats) const;

 private:
  int exit_code() const;  // 143 after SIGTERM first, else 130

  const std::string on_interrupt_;
  std::atomic<bool> cancel_{false};
  std::atomic<int> handled_{0};  // signals whose stop request has been made
  std::atomic<stream::Pipeline*> target_{nullptr};
  stream::SignalWatcher signals_;
};

}  // namespace doppel::apps
