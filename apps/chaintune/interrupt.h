#pragma once
// While an InterruptGuard lives, SIGINT and SIGTERM set a flag instead of ending the process:
// a long computation asks interrupted() at its progress checks, stops, and its temporary
// outputs are removed on the way out (exit 130). A second signal ends the process at once.
// Guards nest: an inner one leaves the outer one in charge.

#include <stdexcept>

namespace chaintune::app {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  [[nodiscard]] static bool interrupted();
};

}  // namespace chaintune::app
