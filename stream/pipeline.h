// The live pipeline: Source ─► [q] ─► stage ─► [q] ─► … ─► Sink, one thread per stage, bounded
// SPSC queues between them (DESIGN.md §1). Stages know nothing of this; the pipeline only wires.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/stage.h"
#include "io/sink.h"
#include "io/source.h"
#include "stream/stats.h"

namespace doppel::stream {

struct PipelineOptions {
  size_t queue_capacity = 4;
  // The source camera, built once per run and handed to every stage's open() (VideoInfo::camera).
  std::optional<Camera> camera;
  // Drop at the source when the first queue is full (live inputs) instead of blocking.
  bool drop_when_full = false;
  // Pace the source at its frame rate, like a camera (a file standing in for a live input).
  bool pace = false;
  std::string trace_path;  // Chrome trace-event JSON, if not empty
  int64_t max_frames = -1; // stop reading after this many frames (-1: the whole input)
  // Called on the source's thread once the input has ended (its end, or max_frames) and before the
  // end of the stream is passed on, so frames a lookahead holds are still in flight; not when a
  // stop request or an error ended the reading. Where a test holds a run to signal its flush.
  std::function<void()> on_input_end;
  // Called on the sink's thread after each frame is written, with the time it was (steady clock):
  // where a long run is sampled as it goes. It must not block.
  std::function<void(const FramePacket&, int64_t written_ns)> on_written;
};

enum class StopMode { none, finish, abandon };

// Why the run ended.
enum class EndReason { end_of_input, error, interrupted, broken_pipe };

// Counts so far, for progress lines while a run goes on.
struct Progress {
  int64_t offered = 0;  // frames read from the source
  int64_t dropped = 0;  // lost at the source: the first queue was full, or the device skipped them
  int64_t written = 0;  // reached the output
  // Each pipeline thread's own CPU time so far (source, each stage, sink, as the stats' names),
  // nanoseconds, as of the last frame it handled.
  std::vector<int64_t> thread_cpu_ns;
};

struct RunResult {
  EndReason reason = EndReason::end_of_input;
  std::optional<Error> error;  // the first error, if any (frames before it were written)
};

class Pipeline {
 public:
  // Throws std::logic_error naming the stage and what it lacks when a stage reads a field no
  // earlier one writes or needs a camera `options` does not give (stream/stage_chain.h).
  Pipeline(std::unique_ptr<io::Source> source, std::vector<std::unique_ptr<Stage>> stages,
           std::unique_ptr<io::Sink> sink, PipelineOptions options);
  ~Pipeline();

  // Runs to the end of input (or a stop request, or an error) and returns why it ended.
  RunResult run();
  // Thread-safe. finish: stop reading and let frames already read reach the output;
  // abandon: drop in-flight frames. A later request can only escalate finish → abandon.
  void request_stop(StopMode mode);
  // Set once a stop is requested; blocking reads poll it to give up early.
  const std::atomic<bool>& stop_flag() const { return stop_reading_; }

  const RunStats& stats() const { return *stats_; }
  // Thread-safe, during the run too.
  Progress progress() const;

 private:
  struct Impl;
  void run_source();
  void run_stage(size_t i);
  void run_sink();
  void fail(const Error& e, EndReason reason);

  std::unique_ptr<io::Source> source_;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::unique_ptr<io::Sink> sink_;
  PipelineOptions options_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<RunStats> stats_;
  std::atomic<bool> stop_reading_{false};
  std::atomic<bool> abort_{false};
  std::atomic<int64_t> offered_{0}, dropped_{0}, written_{0};
};

}  // namespace doppel::stream
