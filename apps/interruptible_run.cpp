#include "apps/interruptible_run.h"

#include <signal.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/exit_codes.h"

namespace doppel::apps {

InterruptibleRun::InterruptibleRun(const Config& config)
    : on_interrupt_(config.get_choice("stream.on_interrupt", {"finish", "abandon"})),
      signals_([this](int signo, int count) {
        cancel_.store(true);
        bool abandon = count > 1 || on_interrupt_ == "abandon";
        spdlog::warn("{}: {}", signo == SIGINT ? "SIGINT" : "SIGTERM",
                     abandon ? "abandoning frames in flight"
                             : "finishing frames in flight (again to abandon)");
        if (auto* p = target_.load()) {
          p->request_stop(abandon ? stream::StopMode::abandon : stream::StopMode::finish);
        }
      }) {}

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
  if (result.reason == stream::EndReason::interrupted) {
    throw Exit{signals_.first_signal() == SIGTERM ? static_cast<int>(ExitCode::terminated)
                                                  : static_cast<int>(ExitCode::interrupted)};
  }
}

}  // namespace doppel::apps
