#include "apps/interruptible_run.h"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/exit_codes.h"

namespace doppel::apps {

InterruptibleRun::InterruptibleRun(const Config& config)
    : on_interrupt_(config.get_choice("stream.on_interrupt", {"finish", "abandon"})),
      signals_([this](int signo, int count) {
        cancel_.store(true);
        bool abandon = count > 1 || on_interrupt_ == "abandon";
        auto* p = target_.load();
        spdlog::warn("{}: {}", signo == SIGINT ? "SIGINT" : "SIGTERM",
                     !p        ? "stopping before the stream starts"
                     : abandon ? "abandoning frames in flight"
                               : "finishing frames in flight (again to abandon)");
        if (p) p->request_stop(abandon ? stream::StopMode::abandon : stream::StopMode::finish);
        handled_.fetch_add(1);
      }) {}

void InterruptibleRun::hold(std::string_view point) {
  const char* at = std::getenv("DOPPEL_HOLD_AT");
  if (at == nullptr || point != at) return;
  std::fprintf(stderr, "doppel: held at %.*s until SIGINT or SIGTERM\n", static_cast<int>(point.size()), point.data());
  std::fflush(stderr);
  while (handled_.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

void InterruptibleRun::stop_if_interrupted() const {
  if (cancel_.load()) throw Exit{exit_code()};
}

int InterruptibleRun::exit_code() const {
  return static_cast<int>(signals_.first_signal() == SIGTERM ? ExitCode::terminated : ExitCode::interrupted);
}

stream::RunResult InterruptibleRun::run(stream::Pipeline& pipeline) {
  target_.store(&pipeline);
  if (cancel_.load()) pipeline.request_stop(stream::StopMode::finish);
  stream::RunResult result = pipeline.run();
  target_.store(nullptr);
  return result;
}

void InterruptibleRun::finish(const stream::RunResult& result, const stream::RunStats& stats) const {
  if (result.reason == stream::EndReason::broken_pipe) throw *result.error;
  if (result.error) {
    // The frames before the fault were written; say how many so nothing is silently lost.
    throw Error(result.error->code(),
                fmt::format("{} ({} frames written)", result.error->what(), stats.frames_out()));
  }
  if (result.reason == stream::EndReason::interrupted) throw Exit{exit_code()};
}

}  // namespace doppel::apps
