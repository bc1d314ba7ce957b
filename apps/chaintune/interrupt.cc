#include "interrupt.h"

#include <csignal>

namespace chaintune::app {

namespace {
int g_depth = 0;
volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_signal(int signal) {
  if (g_interrupted) {  // a second signal: give up politely waiting
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_interrupted = 1;
}
}  // namespace

// Guards nest (the pipeline holds one around the commands it runs): only the outermost
// installs the handlers, clears the flag and restores the defaults.

InterruptGuard::InterruptGuard() {
  if (g_depth++ > 0) return;
  g_interrupted = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

InterruptGuard::~InterruptGuard() {
  if (--g_depth > 0) return;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

bool InterruptGuard::interrupted() { return g_interrupted != 0; }

}  // namespace chaintune::app
