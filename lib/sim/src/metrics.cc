#include "chaintune/sim/metrics.h"

namespace chaintune::sim {

void SettlingTracker::add(double t, double norm) {
  const bool in = norm <= tol_;
  if (in && !inside_) {
    // Entered the band between the previous sample (outside) and this one.
    entered_ = have_prev_ ? t_prev_ + (t - t_prev_) * (m_prev_ - tol_) / (m_prev_ - norm) : t;
  }
  inside_ = in;
  have_prev_ = true;
  t_prev_ = t;
  m_prev_ = norm;
}

}  // namespace chaintune::sim
