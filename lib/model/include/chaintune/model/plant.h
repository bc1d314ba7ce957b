#pragma once
// The extended chained form (1) and its error coordinates (3), (10)-(14).

#include <array>

#include "chaintune/kernel/kernel.h"
#include "chaintune/model/target.h"

namespace chaintune::model {

// Plant state (x1, x2, x3, u1, u2) of (1). Stored as an array so that odeint can integrate it;
// read it through the named accessors.
struct PlantState {
  std::array<double, 5> v{};
  [[nodiscard]] double x1() const { return v[0]; }
  [[nodiscard]] double x2() const { return v[1]; }
  [[nodiscard]] double x3() const { return v[2]; }
  [[nodiscard]] double u1() const { return v[3]; }
  [[nodiscard]] double u2() const { return v[4]; }
};

// Right-hand side of (1) for held torques and given disturbances:
//   x1' = u1, x2' = x3 u1, x3' = u2, u1' = tau1 + d1, u2' = tau2 + d2.
inline void plant_rhs(const std::array<double, 5>& x, std::array<double, 5>& dx, double tau1,
                      double tau2, double d1, double d2) {
  kernel::plant_rhs(x, dx, tau1, tau2, d1, d2);
}

// Error coordinates of the two subsystems (docs/model.md section 3):
//   subsystem 1: (e1, ut1), ut1 = u1 - f1
//   subsystem 2: (e2, xt3, ut2), xt3 = x3 f1 - f2, ut2 = u2 f1 + x3 f1' - f2'
// (the kernel's error coordinates for double).
using ErrorState = kernel::Error<double>;

[[nodiscard]] ErrorState to_error(const PlantState& x, const TargetSample& r);
// Inverse of to_error; needs f1 != 0 (Assumption 2).
[[nodiscard]] PlantState from_error(const ErrorState& z, const TargetSample& r);

// A unicycle in the plane (docs/model.md section 8): position, heading |theta| < pi/2,
// forward speed v and turn rate w.
struct UnicycleState {
  double x = 0, y = 0, theta = 0, v = 0, w = 0;
};

// x1 = x, x2 = y, x3 = tan(theta), u1 = v cos(theta), u2 = w / cos(theta)^2.
[[nodiscard]] PlantState chained_from_unicycle(const UnicycleState& q);
[[nodiscard]] UnicycleState unicycle_from_chained(const PlantState& x);

}  // namespace chaintune::model
