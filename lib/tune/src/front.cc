// NSGA-II (front.h): fast non-dominated sorting, crowding distance, binary tournaments on
// (rank, crowding), simulated binary crossover (eta 15, probability 0.9, per coordinate with
// probability 1/2) and polynomial mutation (eta 20, probability 1/n per coordinate), as in
// Deb et al. (2002), with Deb's constrained domination. Offspring are kept in the box.

#include "chaintune/tune/front.h"


#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "chaintune/core/error.h"
#include "draws.h"

namespace chaintune::tune {

namespace {

constexpr std::uint64_t kFrontStream = 0x6e73676132ULL;  // "nsga2"
constexpr double kEtaCrossover = 15.0, kEtaMutation = 20.0, kCrossoverProbability = 0.9;

// Fronts of `p` by index, best first (Deb's fast non-dominated sort).
std::vector<std::vector<std::size_t>> sort_fronts(const std::vector<FrontPoint>& p) {
  const std::size_t n = p.size();
  std::vector<std::vector<std::size_t>> dominated(n);
  std::vector<int> count(n, 0);
  std::vector<std::vector<std::size_t>> fronts(1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      if (dominates(p[i], p[j])) dominated[i].push_back(j);
      else if (dominates(p[j], p[i])) ++count[i];
    }
    if (count[i] == 0) fronts[0].push_back(i);
  }
  for (std::size_t k = 0; !fronts[k].empty(); ++k) {
    std::vector<std::size_t> next;
    for (std::size_t i : fronts[k])
      for (std::size_t j : dominated[i])
        if (--count[j] == 0) next.push_back(j);
    std::sort(next.begin(), next.end());
    fronts.push_back(std::move(next));
  }
  fronts.pop_back();
  return fronts;
}

// Crowding distance of each member of `front` (infinite at each axis's ends).
std::vector<double> crowding(const std::vector<FrontPoint>& p, const std::vector<std::size_t>& front) {
  const std::size_t m = front.size();
  std::vector<double> d(m, 0.0);
  if (m == 0) return d;
  const std::size_t axes = p[front[0]].axes.size();
  std::vector<std::size_t> order(m);
  for (std::size_t a = 0; a < axes; ++a) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return p[front[x]].axes[a] < p[front[y]].axes[a]; });
    const double lo = p[front[order.front()]].axes[a], hi = p[front[order.back()]].axes[a];
    d[order.front()] = d[order.back()] = std::numeric_limits<double>::infinity();
    if (!(hi > lo) || !std::isfinite(hi - lo)) continue;
    for (std::size_t k = 1; k + 1 < m; ++k)
      d[order[k]] += (p[front[order[k + 1]]].axes[a] - p[front[order[k - 1]]].axes[a]) / (hi - lo);
  }
  return d;
}

}  // namespace

bool dominates(const FrontPoint& p, const FrontPoint& q) {
  const bool pf = p.violation <= 0.0, qf = q.violation <= 0.0;
  if (pf != qf) return pf;
  if (!pf) return p.violation < q.violation;
  bool better = false;
  for (std::size_t a = 0; a < p.axes.size(); ++a) {
    if (p.axes[a] > q.axes[a]) return false;
    better = better || p.axes[a] < q.axes[a];
  }
  return better;
}

std::vector<FrontPoint> non_dominated(const std::vector<FrontPoint>& points) {
  std::vector<FrontPoint> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    bool beaten = false;
    for (std::size_t j = 0; j < points.size() && !beaten; ++j) beaten = j != i && dominates(points[j], points[i]);
    if (!beaten) out.push_back(points[i]);
  }
  return out;
}

FrontResult front_search(const FrontObjective& f, const std::vector<std::vector<double>>& seeds,
                         const std::vector<double>& lo, const std::vector<double>& hi, const FrontOptions& o,
                         const StopRequested& stop, const std::function<void(int, int)>& on_generation) {
  const std::size_t n = lo.size();
  if (n == 0 || hi.size() != n)
    throw InputError({"", 0, "tune.free"}, "bounds of one length >= 1", std::to_string(n));
  const auto size = static_cast<std::size_t>(std::max(4, o.population + o.population % 2));
  detail::Draws draws(o.seed, kFrontStream);
  const auto u = [&draws] { return draws.uniform(); };
  const auto to_x = [&](const std::vector<double>& v) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = lo[i] + v[i] * (hi[i] - lo[i]);
    return x;
  };
  const auto to_u = [&](const std::vector<double>& x) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = hi[i] > lo[i] ? std::clamp((x[i] - lo[i]) / (hi[i] - lo[i]), 0.0, 1.0) : 0.5;
    return v;
  };
  FrontResult result;
  // Judges candidates given in normalised coordinates; seeds keep their exact coordinates.
  const auto judge = [&](const std::vector<std::vector<double>>& us, const std::vector<std::vector<double>>& xs_given) {
    std::vector<std::vector<double>> xs = xs_given;
    for (std::size_t k = xs.size(); k < us.size(); ++k) xs.push_back(to_x(us[k]));
    std::vector<FrontPoint> p = f(xs);
    if (p.size() != xs.size()) throw std::logic_error("front_search: one point per candidate");
    for (std::size_t k = 0; k < p.size(); ++k) p[k].x = xs[k];
    result.evaluations += static_cast<int>(xs.size());
    return p;
  };

  std::vector<std::vector<double>> us, given;
  for (const auto& s : seeds) {
    if (us.size() == size) break;
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = std::clamp(s[i], lo[i], hi[i]);
    given.push_back(x);
    us.push_back(to_u(x));
  }
  while (us.size() < size) {
    std::vector<double> v(n);
    for (double& c : v) c = u();
    us.push_back(v);
  }
  if (stop && stop()) {
    result.termination = Termination::kStopped;
    return result;
  }
  std::vector<FrontPoint> pop = judge(us, given);
  std::vector<std::vector<double>> pop_u = us;
  for (;;) {
    ++result.generations;
    if (on_generation) on_generation(result.generations, result.evaluations);
    // Rank and crowding of the population, for the tournaments.
    const auto fronts = sort_fronts(pop);
    std::vector<std::size_t> rank(pop.size());
    std::vector<double> crowd(pop.size());
    for (std::size_t k = 0; k < fronts.size(); ++k) {
      const std::vector<double> d = crowding(pop, fronts[k]);
      for (std::size_t m = 0; m < fronts[k].size(); ++m) {
        rank[fronts[k][m]] = k;
        crowd[fronts[k][m]] = d[m];
      }
    }
    // The population, best rank first (and by crowding within a rank), is the result so far.
    std::vector<std::size_t> order(pop.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return rank[a] != rank[b] ? rank[a] < rank[b] : crowd[a] > crowd[b];
    });
    result.population.clear();
    for (std::size_t i : order) result.population.push_back(pop[i]);
    if (result.evaluations + static_cast<int>(size) > o.evaluations) return result;
    if (stop && stop()) {
      result.termination = Termination::kStopped;
      return result;
    }
    if (o.deadline && Clock::now() >= *o.deadline) {
      result.termination = Termination::kTimeLimit;
      return result;
    }
    const auto tournament = [&] {
      const auto a = std::min(pop.size() - 1, static_cast<std::size_t>(u() * static_cast<double>(pop.size())));
      const auto b = std::min(pop.size() - 1, static_cast<std::size_t>(u() * static_cast<double>(pop.size())));
      if (rank[a] != rank[b]) return rank[a] < rank[b] ? a : b;
      return crowd[a] >= crowd[b] ? a : b;
    };
    std::vector<std::vector<double>> children;
    while (children.size() < size) {
      std::vector<double> c1 = pop_u[tournament()], c2 = pop_u[tournament()];
      if (u() < kCrossoverProbability)
        for (std::size_t i = 0; i < n; ++i) {
          if (u() >= 0.5) continue;
          const double r = u();
          const double beta = r <= 0.5 ? std::pow(2.0 * r, 1.0 / (kEtaCrossover + 1.0))
                                       : std::pow(1.0 / (2.0 * (1.0 - r)), 1.0 / (kEtaCrossover + 1.0));
          const double a = c1[i], b = c2[i];
          c1[i] = 0.5 * ((1.0 + beta) * a + (1.0 - beta) * b);
          c2[i] = 0.5 * ((1.0 - beta) * a + (1.0 + beta) * b);
        }
      for (auto* c : {&c1, &c2})
        for (std::size_t i = 0; i < n; ++i) {
          if (u() * static_cast<double>(n) >= 1.0) continue;
          const double r = u();
          const double delta = r < 0.5 ? std::pow(2.0 * r, 1.0 / (kEtaMutation + 1.0)) - 1.0
                                       : 1.0 - std::pow(2.0 * (1.0 - r), 1.0 / (kEtaMutation + 1.0));
          (*c)[i] += delta;
        }
      for (auto* c : {&c1, &c2})
        for (double& v : *c) v = std::clamp(v, 0.0, 1.0);
      children.push_back(std::move(c1));
      if (children.size() < size) children.push_back(std::move(c2));
    }
    const std::vector<FrontPoint> offspring = judge(children, {});
    // Parents and offspring together; the next population by fronts, the last by crowding.
    std::vector<FrontPoint> all = pop;
    all.insert(all.end(), offspring.begin(), offspring.end());
    std::vector<std::vector<double>> all_u = pop_u;
    all_u.insert(all_u.end(), children.begin(), children.end());
    std::vector<FrontPoint> next;
    std::vector<std::vector<double>> next_u;
    for (const auto& front : sort_fronts(all)) {
      std::vector<std::size_t> take = front;
      if (next.size() + front.size() > size) {
        const std::vector<double> d = crowding(all, front);
        std::vector<std::size_t> idx(front.size());
        std::iota(idx.begin(), idx.end(), 0);
        std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return d[a] > d[b]; });
        take.clear();
        for (std::size_t k = 0; k < size - next.size(); ++k) take.push_back(front[idx[k]]);
      }
      for (std::size_t i : take) {
        next.push_back(all[i]);
        next_u.push_back(all_u[i]);
      }
      if (next.size() == size) break;
    }
    pop = std::move(next);
    pop_u = std::move(next_u);
  }
}

}  // namespace chaintune::tune
