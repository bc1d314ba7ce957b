#include "interrupt.h"

#include <atomic>
#include <csignal>

namespace chaintune::app {

namespace {
int g_depth = 0;
// Set by the handler, read by the workers' stop checks: a lock-free atomic is both
// async-signal-safe and free of a data race between threads.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_signal(int signal) {
  if (g_interrupted) {  // a second signal: give up politely waiting
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_interrupted = true;
}
}  // namespace

// Guards nest (the pipeline holds one around the commands it runs): only the outermost
// installs the handlers, clears the flag and restores the defaults.

InterruptGuard::InterruptGuard() {
  if (g_depth++ > 0) return;
  g_interrupted = false;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

InterruptGuard::~InterruptGuard() {
  if (--g_depth > 0) return;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

bool InterruptGuard::interrupted() { return g_interrupted.load(); }

}  // namespace chaintune::app
