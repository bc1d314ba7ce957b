#pragma once
// Numerical evidence on the nominal chain (d = 0): convergence from its homogeneous unit
// sphere (Bhat and Bernstein's argument for global finite-time stability of a homogeneous
// system of negative degree) and the homogeneity scaling of settling time.

#include <optional>
#include <vector>

#include "chaintune/control/lemma4.h"
#include "chaintune/sim/nominal_chain.h"

namespace chaintune::verify {

// `count` deterministic points on {z : max_i |z_i|^(1/r_i) = 1}: Euclidean directions (a
// circle for n = 2, a Fibonacci lattice for n = 3, Philox-drawn Gaussian directions beyond)
// dilated onto the homogeneous sphere.
[[nodiscard]] std::vector<std::vector<double>> homogeneous_sphere_points(
    const control::Lemma4Chain& chain, int count);

struct SphereProbe {
  int points = 0;
  int settled = 0;
  int diverged = 0;
  std::optional<double> worst_settling_time;  // over the points that settled
  std::vector<double> worst_point;            // the slowest (or first unsettled) point
};

// Runs the nominal continuous chain from each point; the band is on the homogeneous norm.
[[nodiscard]] SphereProbe probe_sphere(const control::Lemma4Chain& chain,
                                       const std::vector<std::vector<double>>& points,
                                       const sim::ChainRunOptions& options);

struct PowerFit {
  double c = 0.0, p = 0.0;  // T(lambda) = c lambda^p
  double rms_relative = 0.0;
  bool converged = false;
};

// Least-squares fit of T = c lambda^p with relative residuals (Ceres), started from the
// log-log regression. Needs at least two distinct lambda > 0 and T > 0.
[[nodiscard]] PowerFit fit_power_law(const std::vector<double>& lambda,
                                     const std::vector<double>& t);

// Settling times from Delta_lambda z0 with the band scaled by lambda (so homogeneity of degree
// k predicts T(lambda) = lambda^{-k} T(1) exactly); nullopt where a run did not settle.
[[nodiscard]] std::vector<std::optional<double>> dilation_settling_times(
    const control::Lemma4Chain& chain, const std::vector<double>& z0,
    const std::vector<double>& lambdas, const sim::ChainRunOptions& options);

}  // namespace chaintune::verify
