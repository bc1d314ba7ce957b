#include "chaintune/model/plant.h"

#include <cmath>

namespace chaintune::model {

ErrorState to_error(const PlantState& x, const TargetSample& r) {
  return kernel::to_error(x.v, r);
}

PlantState from_error(const ErrorState& z, const TargetSample& r) {
  PlantState x;
  const double x3 = (z.xt3 + r.f2) / r.f1;
  x.v = {z.e1 + r.x1r, z.e2 + r.x2r, x3, z.ut1 + r.f1, (z.ut2 - x3 * r.df1 + r.df2) / r.f1};
  return x;
}

PlantState chained_from_unicycle(const UnicycleState& q) {
  const double c = std::cos(q.theta);
  PlantState x;
  x.v = {q.x, q.y, std::tan(q.theta), q.v * c, q.w / (c * c)};
  return x;
}

UnicycleState unicycle_from_chained(const PlantState& x) {
  UnicycleState q;
  q.x = x.x1();
  q.y = x.x2();
  q.theta = std::atan(x.x3());
  const double c = std::cos(q.theta);
  q.v = x.u1() / c;
  q.w = x.u2() * c * c;
  return q;
}

}  // namespace chaintune::model
