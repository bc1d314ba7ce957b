#include <Random123/philox.h>
#include <Random123/boxmuller.hpp>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "chaintune/verify/probes.h"

namespace chaintune::verify {

namespace {
// Fixed key of the stream for directions in dimension n > 3 (points are part of the method).
constexpr std::uint64_t kSphereStreamKey = 0x73706865726531ULL;  // "sphere1"

std::vector<double> direction(std::size_t n, int j, int count) {
  std::vector<double> s(n, 0.0);
  if (n == 1) {
    s[0] = j % 2 == 0 ? 1.0 : -1.0;
  } else if (n == 2) {
    const double a = 2.0 * std::numbers::pi * (j + 0.5) / count;
    s = {std::cos(a), std::sin(a)};
  } else if (n == 3) {
    // Fibonacci lattice: even coverage of the sphere.
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    const double y = 1.0 - 2.0 * (j + 0.5) / count;
    const double rad = std::sqrt(1.0 - y * y);
    s = {rad * std::cos(golden * j), y, rad * std::sin(golden * j)};
  } else {
    r123::Philox4x64 rng;
    const r123::Philox4x64::key_type key = {{kSphereStreamKey, n}};
    double norm = 0.0;
    for (std::size_t i = 0; i < n; i += 2) {
      const r123::Philox4x64::ctr_type ctr = {{static_cast<std::uint64_t>(j), i, 0, 0}};
      const auto r = rng(ctr, key);
      const auto g = r123::boxmuller(r[0], r[1]);
      s[i] = g.x;
      if (i + 1 < n) s[i + 1] = g.y;
    }
    for (double v : s) norm += v * v;
    for (double& v : s) v /= std::sqrt(norm);
  }
  return s;
}
}  // namespace

std::vector<std::vector<double>> homogeneous_sphere_points(const control::Lemma4Chain& chain,
                                                           int count) {
  std::vector<std::vector<double>> pts;
  const auto& r = chain.r();
  for (int j = 0; j < count; ++j) {
    std::vector<double> s = direction(chain.size(), j, count);
    // Dilate onto the sphere: ||Delta_lambda s|| = lambda ||s||, so lambda = 1 / ||s||.
    const double lambda = 1.0 / sim::homogeneous_norm(chain, s);
    for (std::size_t i = 0; i < s.size(); ++i) s[i] *= std::pow(lambda, r[i]);
    pts.push_back(std::move(s));
  }
  return pts;
}

SphereProbe probe_sphere(const control::Lemma4Chain& chain,
                         const std::vector<std::vector<double>>& points,
                         const sim::ChainRunOptions& options) {
  sim::ChainRunOptions o = options;
  o.homogeneous_norm = true;
  SphereProbe p;
  p.points = static_cast<int>(points.size());
  bool unsettled_seen = false;
  std::vector<sim::ChainJob> jobs;
  for (const auto& z0 : points) jobs.push_back({z0, o});
  const std::vector<sim::ChainRun> runs = sim::simulate_chains(chain, jobs);
  for (std::size_t j = 0; j < points.size(); ++j) {
    const std::vector<double>& z0 = points[j];
    const sim::ChainRun& run = runs[j];
    if (run.diverged) ++p.diverged;
    if (run.settling_time) {
      ++p.settled;
      if (!unsettled_seen && (!p.worst_settling_time || *run.settling_time > *p.worst_settling_time)) {
        p.worst_settling_time = run.settling_time;
        p.worst_point = z0;
      }
    } else if (!unsettled_seen) {
      unsettled_seen = true;
      p.worst_point = z0;
    }
  }
  return p;
}

std::vector<std::optional<double>> dilation_settling_times(const control::Lemma4Chain& chain,
                                                           const std::vector<double>& z0,
                                                           const std::vector<double>& lambdas,
                                                           const sim::ChainRunOptions& options) {
  std::vector<sim::ChainJob> jobs;
  for (double lambda : lambdas) {
    sim::ChainRunOptions o = options;
    o.homogeneous_norm = true;
    o.tolerance = options.tolerance * lambda;
    o.horizon = options.horizon * std::pow(lambda, -chain.k());
    std::vector<double> z(z0.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = std::pow(lambda, chain.r()[i]) * z0[i];
    jobs.push_back({std::move(z), o});
  }
  std::vector<std::optional<double>> out;
  for (const sim::ChainRun& run : sim::simulate_chains(chain, jobs)) out.push_back(run.settling_time);
  return out;
}

}  // namespace chaintune::verify
