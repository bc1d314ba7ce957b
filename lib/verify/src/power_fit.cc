#include <ceres/ceres.h>

#include <cmath>
#include <stdexcept>

#include "chaintune/verify/probes.h"

namespace chaintune::verify {

namespace {

// r = (c lambda^p - T) / T: relative, so long and short settling times weigh alike.
struct PowerResidual {
  double lambda, t;
  template <typename S>
  bool operator()(const S* const c, const S* const p, S* r) const {
    using std::exp;
    r[0] = (c[0] * exp(p[0] * std::log(lambda)) - S(t)) / S(t);
    return true;
  }
};

}  // namespace

PowerFit fit_power_law(const std::vector<double>& lambda, const std::vector<double>& t) {
  if (lambda.size() != t.size() || lambda.size() < 2)
    throw std::invalid_argument("fit_power_law: need two or more (lambda, T) pairs");
  // Start: ordinary least squares of log T = log c + p log lambda.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = static_cast<double>(lambda.size());
  for (std::size_t i = 0; i < lambda.size(); ++i) {
    if (!(lambda[i] > 0) || !(t[i] > 0)) throw std::invalid_argument("fit_power_law: need positive data");
    const double x = std::log(lambda[i]), y = std::log(t[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double denom = m * sxx - sx * sx;
  if (denom == 0.0) throw std::invalid_argument("fit_power_law: need distinct lambda");
  double p = (m * sxy - sx * sy) / denom;
  double c = std::exp((sy - p * sx) / m);

  ceres::Problem problem;
  for (std::size_t i = 0; i < lambda.size(); ++i)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PowerResidual, 1, 1, 1>(new PowerResidual{lambda[i], t[i]}),
        nullptr, &c, &p);
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  PowerFit fit;
  fit.c = c;
  fit.p = p;
  fit.converged = summary.IsSolutionUsable();
  fit.rms_relative = std::sqrt(2.0 * summary.final_cost / m);
  return fit;
}

}  // namespace chaintune::verify
