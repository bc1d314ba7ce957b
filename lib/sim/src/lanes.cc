// The lanes engine (lanes.h): the kernel of loop-inl.h instantiated with a vector of doubles,
// one closed-loop run per lane. Highway's foreach_target.h compiles this file once per SIMD
// target (the part between HWY_BEFORE_NAMESPACE and HWY_AFTER_NAMESPACE), and
// HWY_DYNAMIC_DISPATCH picks the best the CPU has at run time.

// clang-format off
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "lanes.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// clang-format on

#include <hwy/aligned_allocator.h>
#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <utility>
#include <variant>
#include <vector>

#include "chaintune/control/theorem5.h"
#include "chaintune/kernel/number.h"
#include "chaintune/sim/lanes.h"
#include "imperfection_stream.h"
#include "pow_table.h"
#include "run_metrics.h"

#include "lanes_num-inl.h"
#include "lanes_philox-inl.h"
#include "lanes_group-inl.h"

HWY_BEFORE_NAMESPACE();
namespace chaintune::sim::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <int kMaths, std::size_t N>
void RunChains(const control::Lemma4Chain& chain, const ChainJob* jobs, std::size_t count, ChainRun* out) {
  using T = Num<kMaths>;
  const std::size_t lanes = T::lanes();
  // The caller gives at most one job a lane; stated here, where lane j is read for j < count.
  HWY_ASSERT(count >= 1 && count <= lanes && lanes <= kMaxLanes);
  const std::size_t n = chain.size();
  const auto job = [&](std::size_t j) -> const ChainJob& { return jobs[j < count ? j : 0]; };
  const auto per_lane = [&](auto f) {
    HWY_ALIGN double v[kMaxLanes] = {};
    for (std::size_t j = 0; j < lanes; ++j) v[j] = f(j);
    return T::load(v);
  };
  std::array<T, control::Lemma4Chain::kMaxLength> inner, outer, l, next_gain, inv_r;
  for (std::size_t i = 0; i < n; ++i) {
    inner[i] = T(chain.inner_exponent()[i]);
    outer[i] = T(chain.outer_exponent()[i]);
    l[i] = T(chain.l()[i]);
    next_gain[i] = T(chain.next_gain()[i]);
    inv_r[i] = T(1.0 / chain.r()[i]);
  }
  const auto control_of = [&](const std::array<T, N>& z) {
    return k::lemma4_control(n, z.data(), inner.data(), outer.data(), l.data(), next_gain.data());
  };
  struct System {  // z1' = z2, ..., zn' = v_n(z)
    std::size_t n;
    const decltype(control_of)* control;
    void operator()(const std::array<T, N>& z, std::array<T, N>& dz, double) const {
      // n <= N (RunChains' caller picks N for the chain): the loops say so where they index.
      for (std::size_t i = 0; i + 1 < n && i + 1 < N; ++i) dz[i] = z[i + 1];
      dz[std::min(n, N) - 1] = (*control)(z);
      for (std::size_t i = n; i < N; ++i) dz[i] = T(0.0);
    }
  };
  const System sys{n, &control_of};
  const ChainRunOptions& o0 = job(0).options;
  std::array<T, N> z{};
  for (std::size_t i = 0; i < n; ++i) z[i] = per_lane([&](std::size_t j) { return job(j).z0[i]; });
  const T tolerance = per_lane([&](std::size_t j) { return job(j).options.tolerance; });
  const T limit = per_lane([&](std::size_t j) { return job(j).options.divergence_limit; });
  std::array<long, kMaxLanes> steps{};
  long most = 0;
  for (std::size_t j = 0; j < count; ++j) most = std::max(most, steps[j] = std::lround(jobs[j].options.horizon / o0.step));
  std::array<bool, kMaxLanes> done{};
  std::size_t running = count;
  const auto take = [&](std::size_t j, const Mask& inside, const T& entered, const T& peak, bool diverged) {
    ChainRun& r = out[j];
    r.diverged = diverged;
    r.peak_abs_u = peak.lane(j);
    if (!diverged && inside.lane(j)) r.settling_time = entered.lane(j);
    for (std::size_t i = 0; i < N && i < r.z_end.size(); ++i) r.z_end[i] = z[i].lane(j);
    done[j] = true;
    --running;
  };
  Mask inside = T(0.0) < T(0.0);
  T norm_prev(0.0), entered(0.0), peak(0.0), last_out(-1.0);  // chains settle without a dwell (no chattering)
  double t_prev = 0.0;
  for (long step = 0; running > 0; ++step) {
    const double t = static_cast<double>(step) * o0.step;
    T norm(0.0);
    for (std::size_t i = 0; i < n; ++i)
      norm = max_of(norm, o0.homogeneous_norm ? sig(abs_of(z[i]), inv_r[i]) : abs_of(z[i]));
    k::settle_add(inside, norm_prev, entered, last_out, tolerance, {T(t), T(t_prev), T(0.0), false, step == 0}, norm);
    t_prev = t;
    peak = max_of(peak, abs_of(control_of(z)));
    for (std::size_t j = 0; j < count; ++j)
      if (!done[j] && step == steps[j]) take(j, inside, entered, peak, false);
    if (running == 0) break;
    k::rk4_step(sys, z, t, o0.step);
    for (std::size_t j = 0; j < count; ++j) {
      if (done[j]) continue;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = z[i].lane(j);
        if (!std::isfinite(v) || std::fabs(v) > limit.lane(j)) {
          take(j, inside, entered, peak, true);
          break;
        }
      }
    }
  }
}

template <int kMaths>
void RunChainGroupFor(const control::Lemma4Chain& chain, const ChainJob* jobs, std::size_t count, ChainRun* out) {
  switch (chain.size()) {
    case 1: return RunChains<kMaths, 1>(chain, jobs, count, out);
    case 2: return RunChains<kMaths, 2>(chain, jobs, count, out);
    case 3: return RunChains<kMaths, 3>(chain, jobs, count, out);
    case 4: return RunChains<kMaths, 4>(chain, jobs, count, out);
    default: return RunChains<kMaths, control::Lemma4Chain::kMaxLength>(chain, jobs, count, out);
  }
}

void RunChainGroup(const control::Lemma4Chain& chain, const ChainJob* jobs, std::size_t count, ChainRun* out,
                   int maths) {
  if (count == 0 || count > kWays * vector_lanes()) throw std::invalid_argument("simulate_chain_group: 1 to lanes jobs");
  if (static_cast<LaneMaths>(maths) == LaneMaths::kVector) {
    RunChainGroupFor<static_cast<int>(LaneMaths::kVector)>(chain, jobs, count, out);
  } else {
    RunChainGroupFor<static_cast<int>(LaneMaths::kScalar)>(chain, jobs, count, out);
  }
}

template <int kMaths>
void RunGroup(const Study* const* studies, std::size_t count, RunSummary* out, const RunControl& control) {
  if (count == 0 || count > kWays * vector_lanes()) throw std::invalid_argument("simulate_lane_group: 1 to lanes studies");
  Group<kMaths>(studies, count).run(out, control);
}

void RunLaneGroup(const Study* const* studies, std::size_t count, RunSummary* out,
                  const RunControl& control, int maths) {
  switch (static_cast<LaneMaths>(maths)) {
    case LaneMaths::kVector: return RunGroup<static_cast<int>(LaneMaths::kVector)>(studies, count, out, control);
    case LaneMaths::kScalar: return RunGroup<static_cast<int>(LaneMaths::kScalar)>(studies, count, out, control);
    case LaneMaths::kScalarNudged:
      return RunGroup<static_cast<int>(LaneMaths::kScalarNudged)>(studies, count, out, control);
  }
}

// sig over arrays, a vector at a time (the tail padded with x = 0, a = 1).
void EvaluateSig(const double* x, const double* a, double* out, std::size_t n, int maths) {
  const std::size_t lanes = kWays * vector_lanes();
  for (std::size_t i = 0; i < n; i += lanes) {
    HWY_ALIGN double xs[kMaxLanes] = {}, as[kMaxLanes] = {}, r[kMaxLanes] = {};
    for (std::size_t j = 0; j < lanes; ++j) {
      xs[j] = i + j < n ? x[i + j] : 0.0;
      as[j] = i + j < n ? a[i + j] : 1.0;
    }
    if (maths == static_cast<int>(LaneMaths::kVector)) {
      using V = Num<static_cast<int>(LaneMaths::kVector)>;
      sig(V::load(xs), V::load(as)).store(r);
    } else {
      using S = Num<static_cast<int>(LaneMaths::kScalar)>;
      sig(S::load(xs), S::load(as)).store(r);
    }
    for (std::size_t j = 0; j < lanes && i + j < n; ++j) out[i + j] = r[j];
  }
}

// sig over an array with one exponent, through its tables (PowFixed) when make_pow_table
// accepts it and the target takes them (vectors with a fused multiply-add): whether they served.
bool EvaluateSigFixed(const double* x, double a, double* out, std::size_t n) {
  using V = Num<static_cast<int>(LaneMaths::kVector)>;
  PowTable table;
  const Power<V> power{V(a), make_pow_table(a, table) ? &table : nullptr};
  const std::size_t lanes = kWays * vector_lanes();
  for (std::size_t i = 0; i < n; i += lanes) {
    HWY_ALIGN double xs[kMaxLanes] = {}, r[kMaxLanes] = {};
    for (std::size_t j = 0; j < lanes; ++j) xs[j] = i + j < n ? x[i + j] : 0.0;
    sig(V::load(xs), power).store(r);
    for (std::size_t j = 0; j < lanes && i + j < n; ++j) out[i + j] = r[j];
  }
  return kVectorPow && power.table != nullptr;  // without vector powers sig(Num, Power) takes std::pow
}

std::size_t LaneCount() { return kWays * vector_lanes(); }
const char* ChosenTargetName() { return hwy::TargetName(HWY_TARGET); }

}  // namespace chaintune::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace chaintune::sim {

HWY_EXPORT(RunLaneGroup);
HWY_EXPORT(RunChainGroup);
HWY_EXPORT(LaneCount);
HWY_EXPORT(EvaluateSig);
HWY_EXPORT(EvaluateSigFixed);
HWY_EXPORT(ChosenTargetName);

LanesTarget lanes_target() {
  return {HWY_DYNAMIC_DISPATCH(ChosenTargetName)(), HWY_DYNAMIC_DISPATCH(LaneCount)()};
}

std::vector<std::string> available_lanes_targets() {
  std::vector<std::string> names;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(t));
  return names;
}

bool restrict_lanes_target(std::string_view name) {
  const std::int64_t before = hwy::SupportedTargets();
  hwy::SetSupportedTargetsForTest(0);  // 0: the CPU's own set again, to look the name up in
  std::int64_t chosen = name.empty() ? hwy::SupportedTargets() : 0;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets())
    if (name == hwy::TargetName(t)) chosen = t;
  const bool found = chosen != 0;
  if (!found) chosen = before;  // unknown: leave the restriction as it was
  if (!name.empty() || !found) hwy::SetSupportedTargetsForTest(chosen);
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
  return found;
}

void lanes_sig(std::span<const double> x, std::span<const double> a, std::span<double> out,
               LaneMaths maths) {
  if (a.size() != x.size() || out.size() != x.size())
    throw std::invalid_argument("lanes_sig: x, a and out of different sizes");
  HWY_DYNAMIC_DISPATCH(EvaluateSig)(x.data(), a.data(), out.data(), x.size(), static_cast<int>(maths));
}

bool lanes_sig_fixed(std::span<const double> x, double a, std::span<double> out) {
  if (out.size() != x.size()) throw std::invalid_argument("lanes_sig_fixed: x and out of different sizes");
  return HWY_DYNAMIC_DISPATCH(EvaluateSigFixed)(x.data(), a, out.data(), x.size());
}

void simulate_chain_group(const control::Lemma4Chain& chain, std::span<const ChainJob> jobs, std::span<ChainRun> out,
                          LaneMaths maths) {
  if (jobs.empty()) return;
  if (out.size() != jobs.size()) throw std::invalid_argument("simulate_chain_group: a run count that differs");
  for (const ChainJob& j : jobs) {
    j.options.validate();
    if (j.z0.size() != chain.size()) throw std::invalid_argument("simulate_chain_group: z0 of another length");
    if (j.options.step != jobs[0].options.step || j.options.homogeneous_norm != jobs[0].options.homogeneous_norm)
      throw std::invalid_argument("simulate_chain_group: jobs of different steps or norms");
  }
  HWY_DYNAMIC_DISPATCH(RunChainGroup)(chain, jobs.data(), jobs.size(), out.data(), static_cast<int>(maths));
}

void simulate_lane_group(std::span<const Study* const> studies, std::span<RunSummary> out,
                         const RunControl& control, LaneMaths maths) {
  const LanesTarget target = lanes_target();
  if (studies.empty()) return;
  if (studies.size() > target.lanes || out.size() != studies.size())
    throw std::invalid_argument("simulate_lane_group: more studies than lanes, or a summary count that differs");
  const std::string structure = lanes_structure(*studies[0]);
  for (const Study* s : studies) {
    if (const auto why = lanes_unsupported(*s)) throw std::invalid_argument("simulate_lane_group: " + *why);
    if (lanes_structure(*s) != structure)
      throw std::invalid_argument("simulate_lane_group: studies of different structures");
  }
  HWY_DYNAMIC_DISPATCH(RunLaneGroup)(studies.data(), studies.size(), out.data(), control,
                                     static_cast<int>(maths));
}

}  // namespace chaintune::sim
#endif  // HWY_ONCE
