#pragma once
// Progress on stderr for work that runs longer than a couple of seconds: silent before that,
// then a line updated in place on a terminal (or a line every few seconds elsewhere).

#include <chrono>
#include <string>

namespace chaintune::app {

class ProgressLine {
 public:
  // `label` starts each line ("simulate"); quiet = never print.
  ProgressLine(std::string label, bool quiet);
  ~ProgressLine();
  // `what` describes how far the work is ("t = 12.5 of 2000 s"); `fraction` in [0, 1], or 0
  // when unknown (then no estimate of the time left is shown).
  void update(const std::string& what, double fraction);
  // Ends the line, if one was started.
  void done();

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool quiet_, tty_, shown_ = false;
  Clock::time_point start_, last_;
};

}  // namespace chaintune::app
