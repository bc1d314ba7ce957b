#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace chaintune::app {

namespace {
// Work shorter than this shows no progress at all.
constexpr auto kSilentFor = std::chrono::seconds(2);
// Between updates: in place on a terminal, a new line elsewhere (logs stay short).
constexpr auto kTerminalInterval = std::chrono::milliseconds(250);
constexpr auto kLogInterval = std::chrono::seconds(10);
}  // namespace

ProgressLine::ProgressLine(std::string label, bool quiet)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(Clock::now()),
      last_(start_) {}

ProgressLine::~ProgressLine() { done(); }

void ProgressLine::update(const std::string& what, double fraction) {
  if (quiet_) return;
  const auto now = Clock::now();
  if (now - start_ < kSilentFor) return;
  if (shown_ && now - last_ < (tty_ ? kTerminalInterval : kLogInterval)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (fraction > 0.0) {
    const double left = elapsed * (1.0 - fraction) / fraction;
    std::fprintf(stderr, "%s%s: %s (%.0f%%, %.0f s elapsed, about %.0f s left)%s", tty_ ? "\r" : "",
                 label_.c_str(), what.c_str(), 100.0 * fraction, elapsed, left, tty_ ? "\033[K" : "\n");
  } else {
    std::fprintf(stderr, "%s%s: %s (%.0f s elapsed)%s", tty_ ? "\r" : "", label_.c_str(), what.c_str(),
                 elapsed, tty_ ? "\033[K" : "\n");
  }
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::done() {
  if (shown_ && tty_) std::fputc('\n', stderr);
  shown_ = false;
}

}  // namespace chaintune::app
