// CMA-ES with IPOP restarts, a generation per batch (population.h). The update follows
// Hansen, "The CMA Evolution Strategy: A Tutorial" (2016), equations (5)-(47) with the default
// strategy parameters of its Table 1 (positive recombination weights on the best mu = lambda/2);
// the restart rule is Auger and Hansen's IPOP (CEC 2005): a run ends when its step is below
// 1e-4 of the box in every coordinate, when its best key has not improved for 10 + 30 n / lambda
// generations, or when the covariance's condition number passes 1e14, and the next run
// doubles lambda. Bounds: a coordinate that leaves [0, 1] is reflected back into it, and the
// update uses the reflected point (what was evaluated).

#include "chaintune/tune/population.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "chaintune/core/error.h"
#include "draws.h"

namespace chaintune::tune {

namespace {

constexpr std::uint64_t kPopulationStream = 0x636d61657321ULL;  // "cmaes!": its own Philox stream
constexpr double kMinStep = 1e-4;        // of the box, in every coordinate: converged
constexpr double kMaxCondition = 1e14;

// Into [0, 1] by reflection at the faces (a point far outside folds back and forth).
double reflect(double u) {
  u = std::fmod(std::fabs(u), 2.0);
  return u > 1.0 ? 2.0 - u : u;
}

}  // namespace

SearchSummary population_search(const BatchObjective& f, const std::vector<double>& x_start,
                                const std::vector<double>& lo, const std::vector<double>& hi,
                                const PopulationOptions& o, const StopRequested& stop,
                                const std::function<void(const Generation&)>& on_generation) {
  const std::size_t n = lo.size();
  if (n == 0 || hi.size() != n || x_start.size() != n)
    throw InputError({"", 0, "tune.free"}, "start and bounds of one length >= 1", std::to_string(x_start.size()));
  using Vec = Eigen::VectorXd;
  using Mat = Eigen::MatrixXd;
  const auto dim = static_cast<double>(n);
  detail::Draws draws(o.seed, kPopulationStream);
  SearchSummary summary;
  summary.best_value = HUGE_VAL;
  summary.best_x.resize(n);
  for (std::size_t i = 0; i < n; ++i) summary.best_x[i] = std::clamp(x_start[i], lo[i], hi[i]);
  const auto to_x = [&](const Vec& u) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = lo[i] + u[static_cast<Eigen::Index>(i)] * (hi[i] - lo[i]);
    return x;
  };
  const auto ni = static_cast<Eigen::Index>(n);
  Vec start_u(ni);
  for (std::size_t i = 0; i < n; ++i)
    start_u[static_cast<Eigen::Index>(i)] = hi[i] > lo[i] ? (summary.best_x[i] - lo[i]) / (hi[i] - lo[i]) : 0.5;

  int lambda = o.population > 0 ? o.population : 4 + static_cast<int>(std::floor(3.0 * std::log(dim)));
  lambda += lambda % 2;
  int generation = 0;
  bool start_pending = true;  // the start is the first generation's first member
  for (int restart = 0; summary.evaluations < o.evaluations; ++restart, lambda *= 2) {
    // Strategy parameters (Tutorial, Table 1).
    const int mu = lambda / 2;
    Vec w(mu);
    for (int i = 0; i < mu; ++i) w[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
    w /= w.sum();
    const double mu_eff = 1.0 / w.squaredNorm();
    const double c_sigma = (mu_eff + 2.0) / (dim + mu_eff + 5.0);
    const double d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff - 1.0) / (dim + 1.0)) - 1.0) + c_sigma;
    const double c_c = (4.0 + mu_eff / dim) / (dim + 4.0 + 2.0 * mu_eff / dim);
    const double c_1 = 2.0 / ((dim + 1.3) * (dim + 1.3) + mu_eff);
    const double c_mu = std::min(1.0 - c_1, 2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((dim + 2.0) * (dim + 2.0) + mu_eff));
    const double chi_n = std::sqrt(dim) * (1.0 - 1.0 / (4.0 * dim) + 1.0 / (21.0 * dim * dim));
    const int patience = 10 + static_cast<int>(std::ceil(30.0 * dim / lambda));

    Vec mean(ni);
    for (Eigen::Index i = 0; i < ni; ++i) mean[i] = restart == 0 ? 0.5 : draws.uniform();
    double sigma = o.sigma;
    Vec p_sigma = Vec::Zero(ni), p_c = Vec::Zero(ni);
    Mat C = Mat::Identity(ni, ni), B = Mat::Identity(ni, ni);
    Vec D = Vec::Ones(ni);
    double run_best = HUGE_VAL;
    int since_best = 0;
    for (;;) {
      if (stop && stop()) {
        summary.termination = Termination::kStopped;
        return summary;
      }
      if (o.deadline && Clock::now() >= *o.deadline) {
        summary.termination = Termination::kTimeLimit;
        return summary;
      }
      const int count = std::min(lambda, o.evaluations - summary.evaluations);
      if (count < mu) return summary;  // the budget's rest cannot make a generation
      // Sample: u_k = reflect(m + sigma B D z_k).
      std::vector<Vec> u(static_cast<std::size_t>(count));
      std::vector<std::vector<double>> xs(static_cast<std::size_t>(count));
      for (int k = 0; k < count; ++k) {
        Vec z(ni);
        for (Eigen::Index i = 0; i < ni; ++i) z[i] = draws.normal();
        Vec y = mean + sigma * (B * D.asDiagonal() * z);
        for (Eigen::Index i = 0; i < ni; ++i) y[i] = reflect(y[i]);
        const bool start = k == 0 && start_pending;
        u[static_cast<std::size_t>(k)] = start ? start_u : y;
        xs[static_cast<std::size_t>(k)] = start ? summary.best_x : to_x(y);  // the start as given
      }
      start_pending = false;
      const std::vector<double> keys = f(xs);
      if (keys.size() != xs.size()) throw std::logic_error("population_search: one key per candidate");
      summary.evaluations += count;
      ++generation;
      std::vector<int> order(static_cast<std::size_t>(count));
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return keys[static_cast<std::size_t>(a)] < keys[static_cast<std::size_t>(b)];
      });
      const double gen_best = keys[static_cast<std::size_t>(order[0])];
      if (gen_best < summary.best_value) {
        summary.best_value = gen_best;
        summary.best_x = xs[static_cast<std::size_t>(order[0])];
      }
      if (gen_best < run_best) {
        run_best = gen_best;
        since_best = 0;
      } else {
        ++since_best;
      }

      // Recombination, evolution paths, covariance and step (Tutorial, (39)-(47)).
      const Vec old = mean;
      mean.setZero();
      for (int i = 0; i < mu; ++i) mean += w[i] * u[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
      const Vec step = (mean - old) / sigma;
      const Mat inv_sqrt_c = B * D.cwiseInverse().asDiagonal() * B.transpose();
      p_sigma = (1.0 - c_sigma) * p_sigma + std::sqrt(c_sigma * (2.0 - c_sigma) * mu_eff) * (inv_sqrt_c * step);
      const double norm_ratio =
          p_sigma.norm() / std::sqrt(1.0 - std::pow(1.0 - c_sigma, 2.0 * generation)) / chi_n;
      const bool h_sigma = norm_ratio < 1.4 + 2.0 / (dim + 1.0);
      p_c = (1.0 - c_c) * p_c + (h_sigma ? std::sqrt(c_c * (2.0 - c_c) * mu_eff) : 0.0) * step;
      Mat rank_mu = Mat::Zero(ni, ni);
      for (int i = 0; i < mu; ++i) {
        const Vec d = (u[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] - old) / sigma;
        rank_mu += w[i] * d * d.transpose();
      }
      const double delta_h = h_sigma ? 0.0 : c_c * (2.0 - c_c);
      C = (1.0 - c_1 - c_mu + c_1 * delta_h) * C + c_1 * p_c * p_c.transpose() + c_mu * rank_mu;
      sigma *= std::exp((c_sigma / d_sigma) * (p_sigma.norm() / chi_n - 1.0));
      sigma = std::min(sigma, 1.0);  // never wider than the box
      C = 0.5 * (C + C.transpose());
      Eigen::SelfAdjointEigenSolver<Mat> eig(C);
      B = eig.eigenvectors();
      D = eig.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
      if (on_generation) on_generation({generation, restart, lambda, sigma, summary.evaluations});

      const double widest = sigma * C.diagonal().cwiseSqrt().maxCoeff();
      const double condition = (D.maxCoeff() / D.minCoeff()) * (D.maxCoeff() / D.minCoeff());
      if (widest < kMinStep || since_best >= patience || condition > kMaxCondition || !std::isfinite(sigma)) break;
    }
  }
  return summary;
}

}  // namespace chaintune::tune
