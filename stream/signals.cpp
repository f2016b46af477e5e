#include "stream/signals.h"

#include <pthread.h>
#include <signal.h>

#include <ctime>

namespace doppel::stream {

namespace {
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

SignalWatcher::SignalWatcher(std::function<void(int, int)> on_signal)
    : on_signal_(std::move(on_signal)) {
  ::signal(SIGPIPE, SIG_IGN);
  // A file grown past RLIMIT_FSIZE is a write error naming it (EFBIG, exit 4), not a core dump.
  ::signal(SIGXFSZ, SIG_IGN);
  sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this, set] {
    int count = 0;
    const timespec tick{0, 50'000'000};
    while (!done_.load()) {
      int signo = sigtimedwait(&set, nullptr, &tick);
      if (signo <= 0) continue;
      int expected = 0;
      first_.compare_exchange_strong(expected, signo);
      on_signal_(signo, ++count);
    }
  });
}

SignalWatcher::~SignalWatcher() {
  done_.store(true);
  thread_.join();
  // Signals stay blocked: one that arrives after the run is over must not kill the process
  // half-way through writing its reports.
}

}  // namespace doppel::stream
