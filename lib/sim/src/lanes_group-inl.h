// A group of closed-loop runs in the lanes (lanes.cc): one study per lane, the plant, the
// target, the disturbances, the imperfections and the controller of Theorem 5 evaluated a
// vector at a time by the kernel of loop-inl.h, and each lane's summary as the scalar path's.

// Per-target include guard (Highway's convention for -inl.h headers): lanes.cc includes this
// once per SIMD target.
#if defined(CHAINTUNE_SIM_LANES_GROUP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CHAINTUNE_SIM_LANES_GROUP_INL_H_
#undef CHAINTUNE_SIM_LANES_GROUP_INL_H_
#else
#define CHAINTUNE_SIM_LANES_GROUP_INL_H_
#endif

#include <hwy/aligned_allocator.h>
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
#include "chaintune/sim/lanes.h"
#include "imperfection_stream.h"
#include "lanes_num-inl.h"
#include "lanes_philox-inl.h"
#include "run_metrics.h"

HWY_BEFORE_NAMESPACE();
namespace chaintune::sim::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <int kMaths>
class Group {
 public:
  using T = Num<kMaths>;

  // Not copied nor moved: chain_'s powers point at chain_'s own tables.
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;
  Group(const Study* const* studies, std::size_t count) : studies_(studies), count_(count) {
    lanes_ = T::lanes();
    for (std::size_t j = 0; j < lanes_; ++j) {
      const Study& s = study(j);
      controllers_.emplace_back(s.gains, s.controller_options());
      switching_.push_back(controllers_.back().switching_gains());
    }
  }

  // `log` receives lane 0's trajectory; `progress` may stop the group (every lane still running
  // ends as stopped).
  void run(RunSummary* out, const RunControl& rc) {
    out_ = out;
    control_ = &rc;
    const Study& s0 = study(0);
    const SimulationOptions& o = s0.simulation;
    period_ = o.control_period;
    n_ = std::lround(o.horizon / period_);
    mode_ = {o.sign_estimate == control::SignEstimate::kOracle, o.filter_sign == control::FilterSign::kImplicit};
    setup_constants();
    setup_imperfections();
    for (std::size_t c = 0; c < 5; ++c)
      x0_[c] = x_[c] = gather([c](const Study& s) { return model::from_error(s.initial, s.target.eval(0.0)).v[c]; });
    for (std::size_t i = 0; i < 2; ++i) {
      filter_[i] = {gather_lane([&](std::size_t j) { return controllers_[j].filter_decay(i); }),
                    gather_lane([&](std::size_t j) { return controllers_[j].filter_gain(i); }),
                    T(0.0), T(0.0), T(0.0), T(0.0)};  // tau_ir(0) = 0 (16), (17)
    }
    done_ = {};
    for (std::size_t j = count_; j < lanes_; ++j) done_[j] = true;
    running_ = count_;
    k::LoopConstants<T> c;
    c.n = n_;
    c.period = period_;
    c.limits = limits_;
    c.tau_max = tau_max_;
    c.input_gain = input_gain_;
    c.divergence_limit = divergence_limit_;
    c.exact_hold = gather([](const Study& s) { return s.imperfections.jitter == 0.0 ? 1.0 : 0.0; }) == 1.0;
    c.give_up_after = rc.give_up_after;
    k::sampled_loop(*this, c, x_);
  }

  // ---- the hooks of k::sampled_loop --------------------------------------------------------------

  // detail::sampling_instant of every lane: t_k + jitter_j theta draw_j, draw (k / 4, k % 4) of the
  // jitter stream (one vector Philox block every four instants).
  T instant(long step) {
    const T t(static_cast<double>(step) * period_);
    if (!jitter_ || step == 0 || step == n_) return t;
    const auto u = static_cast<std::uint64_t>(step);
    if (!jitter_block_filled_ || jitter_block_ != u / 4) {
      jitter_draws_ = jitter_philox_.symmetric<T>(u / 4, 0);
      jitter_block_ = u / 4;
      jitter_block_filled_ = true;
    }
    const T& draw = jitter_draws_[u % 4];
    return select(jitter_amount_ == 0.0, t, t + jitter_amount_ * period_ * draw);
  }

  bool stop(long step, const T& t) const {
    const RunProgress& progress = control_->progress;
    return progress && step > 0 && step % kProgressStride == 0 && !progress(t.lane(0));
  }

  // d1(t), d2(t), remembered at the last two times asked (kernel::RecentValues).
  std::array<T, 2> disturbance(const T& t) const {
    return recent_.at(t, [this](const T& s) { return disturbances_at(s); });
  }

  k::Sample<T> target(const T& t) const {
    k::Sample<T> r;
    const model::TargetVariant& v0 = study(0).target.variant();
    if (std::holds_alternative<model::ConstantVelocityTarget>(v0)) {
      r = k::constant_velocity(cv_x0_, cv_velocity_, t);
    } else if (std::holds_alternative<model::SinusoidTarget>(v0)) {
      const SinusoidCoordinate& a = sinusoid_[0];
      const SinusoidCoordinate& b = sinusoid_[1];
      k::sinusoid_coordinate(a.x0, a.c, a.a, a.w, a.phi, a.sin_phi, a.cos_phi, t, r.x1r, r.f1, r.df1, r.ddf1);
      k::sinusoid_coordinate(b.x0, b.c, b.a, b.w, b.phi, b.sin_phi, b.cos_phi, t, r.x2r, r.f2, r.df2, r.ddf2);
    } else {
      std::array<model::TargetSample, kMaxLanes> s;
      for (std::size_t j = 0; j < lanes_; ++j) s[j] = study(j).target.eval(t.lane(j));
      auto of = [&](double model::TargetSample::*field) {
        return gather_lane([&](std::size_t j) { return s[j].*field; });
      };
      r = {of(&model::TargetSample::x1r), of(&model::TargetSample::x2r), of(&model::TargetSample::f1),
           of(&model::TargetSample::f2),  of(&model::TargetSample::df1), of(&model::TargetSample::df2),
           of(&model::TargetSample::ddf1), of(&model::TargetSample::ddf2)};
    }
    return r;
  }

  // What the law acts on: the state measured with each lane's noise, D_j samples ago (as the
  // scalar path's ScalarEngine::control).
  k::Output<T> control(long step, const T&, const std::array<T, 5>& x, const k::Sample<T>& ref,
                       const k::Error<T>& z, const std::array<T, 2>& d) {
    if (!measured_) return law(z, x, ref, d, step > 0);
    const long size = static_cast<long>(ring_size_);
    Measurement& m = seen_[static_cast<std::size_t>(step % size)];  // written in place
    m.x = x;
    m.ref = ref;
    m.d = d;
    for (std::size_t c = 0; c < 5; ++c) {
      if (!noisy_[c]) continue;
      // Draw NoiseDraws::index(step, c), output i % 4 of block i / 4, as ImperfectionStream
      // draws it (every lane of a group has the same noisy components: lanes_structure).
      const std::uint64_t i = noise_draws_.index(step, c);
      if (!noise_block_filled_ || noise_block_ != i / 4) {
        noise_draws_block_ = noise_philox_.symmetric<T>(i / 4, 0);
        noise_block_ = i / 4;
        noise_block_filled_ = true;
      }
      m.x[c] = x[c] + noise_[c] * noise_draws_block_[i % 4];
    }
    m.z = k::to_error(m.x, ref);
    if (same_delay_) {
      const Measurement& a = seen_[static_cast<std::size_t>(std::max(0L, step - delay_[0]) % size)];
      return law(a.z, a.x, a.ref, a.d, step > 0);
    }
    // Lanes with different delays: for each delay the group holds, the slot it reads, blended
    // into the lanes of that delay (a gather per field measured slower on the AVX-512 EPYC cores).
    Measurement a = seen_[static_cast<std::size_t>(std::max(0L, step - delays_[0]) % size)];
    for (std::size_t v = 1; v < distinct_delays_; ++v) {
      const Measurement& b = seen_[static_cast<std::size_t>(std::max(0L, step - delays_[v]) % size)];
      const Mask in = delay_lanes_[v];
      for (std::size_t c = 0; c < 5; ++c) a.x[c] = select(in, b.x[c], a.x[c]);
      a.z = {select(in, b.z.e1, a.z.e1), select(in, b.z.ut1, a.z.ut1), select(in, b.z.e2, a.z.e2),
             select(in, b.z.xt3, a.z.xt3), select(in, b.z.ut2, a.z.ut2)};
      a.ref = {select(in, b.ref.x1r, a.ref.x1r), select(in, b.ref.x2r, a.ref.x2r), select(in, b.ref.f1, a.ref.f1),
               select(in, b.ref.f2, a.ref.f2), select(in, b.ref.df1, a.ref.df1), select(in, b.ref.df2, a.ref.df2),
               select(in, b.ref.ddf1, a.ref.ddf1), select(in, b.ref.ddf2, a.ref.ddf2)};
      for (std::size_t c = 0; c < 2; ++c) a.d[c] = select(in, b.d[c], a.d[c]);
    }
    return law(a.z, a.x, a.ref, a.d, step > 0);
  }

  // The plant (1) over the hold with the held torques; RK4 never fails.
  Mask advance(std::array<T, 5>& x, const T& tau1, const T& tau2, const T& t, const T& hold) const {
    const Plant plant{this, tau1, tau2};
    const int substeps = study(0).simulation.substeps;
    const T h = hold / static_cast<double>(substeps);
    for (int i = 0; i < substeps; ++i) k::rk4_step(plant, x, t + static_cast<double>(i) * h, h);
    return T(0.0) < T(0.0);
  }

  void log(long step, const T& t, const k::Error<T>& z, const std::array<T, 5>& x, const k::Sample<T>& ref,
           const std::array<T, 2>& d, const k::Output<T>& u, const std::array<T, 2>& tau,
           const std::array<T, 2>& eps) const {
    TrajectoryLog* log = control_->log;
    if (log == nullptr || done_[0] || (step % study(0).simulation.log_decimation != 0 && step != n_)) return;
    log_lane0(log, t.lane(0), z, x, ref, d, u, tau, eps);
  }

  // Asked four times a step, nearly always of no lane: the test inline, the endings out of line.
  HWY_INLINE void end(Mask ending, const T& t_end, k::Ending how, const std::array<k::MetricsState<T>, 2>& m,
                      long samples) {
    if (!ending.none()) end_lanes(ending, t_end, how, m, samples);
  }
  HWY_NOINLINE void end_lanes(Mask ending, const T& t_end, k::Ending how, const std::array<k::MetricsState<T>, 2>& m,
                              long samples) {
    for (std::size_t j = 0; j < count_; ++j) {
      if (done_[j] || !ending.lane(j)) continue;
      out_[j] = finish_lane(m, j, samples, t_end.lane(j), static_cast<detail::Ending>(how));
      done_[j] = true;
      --running_;
    }
    // A lane that has ended restarts from its initial state, so that a diverged lane's NaN or
    // huge numbers do not send every later pow of the group down std::pow's slow path.
    const Mask ended = gather_lane([&](std::size_t j) { return done_[j] ? 1.0 : 0.0; }) == 1.0;
    for (std::size_t c = 0; c < 5; ++c) x_[c] = select(ended, x0_[c], x_[c]);
  }
  [[nodiscard]] bool running() const { return running_ > 0; }

 private:
  const Study& study(std::size_t j) const { return *studies_[j < count_ ? j : 0]; }

  // One value per lane, from lane j's study or from its index.
  template <class F>
  T gather(F f) const {
    return gather_lane([&](std::size_t j) { return f(study(j)); });
  }
  template <class F>
  T gather_lane(F f) const {
    HWY_ALIGN double v[kMaxLanes] = {};
    for (std::size_t j = 0; j < lanes_; ++j) v[j] = f(j);
    return T::load(v);
  }

  // A sine-sum signal of every lane: offset and terms as vectors.
  struct SineSum {
    T offset;
    std::size_t n = 0;
    hwy::AlignedUniquePtr<T[]> a, w, phi;  // std::vector does not align to a 512-bit vector
  };
  // A sinusoid coordinate of every lane's target.
  struct SinusoidCoordinate {
    T x0, c, a, w, phi, sin_phi, cos_phi;
  };

  void setup_imperfections() {
    jitter_ = measured_ = false;
    long max_delay = 0;
    std::array<std::uint64_t, kMaxLanes> seeds{};
    for (std::size_t j = 0; j < lanes_; ++j) {
      const Imperfections& imp = study(j).imperfections;
      seeds[j] = imp.seed;
      jitter_ = jitter_ || imp.jitter != 0.0;
      delay_[j] = std::min<long>(imp.delay_periods, n_);  // a delay past the run acts on sample 0
      max_delay = std::max(max_delay, delay_[j]);
    }
    same_delay_ = true;
    for (std::size_t j = 1; j < lanes_; ++j) same_delay_ = same_delay_ && delay_[j] == delay_[0];
    distinct_delays_ = 0;
    for (std::size_t j = 0; j < lanes_; ++j) {
      const long dj = delay_[j];
      if (std::find(delays_.begin(), delays_.begin() + static_cast<std::ptrdiff_t>(distinct_delays_), dj) !=
          delays_.begin() + static_cast<std::ptrdiff_t>(distinct_delays_))
        continue;
      delays_[distinct_delays_] = dj;
      delay_lanes_[distinct_delays_] = gather_lane([&](std::size_t m) { return delay_[m] == dj ? 1.0 : 0.0; }) == 1.0;
      ++distinct_delays_;
    }
    for (std::size_t c = 0; c < 5; ++c) {
      noise_[c] = gather([c](const Study& s) { return s.imperfections.noise[c]; });
      noisy_[c] = study(0).imperfections.noise[c] > 0.0;  // the same in every lane (lanes_structure)
      measured_ = measured_ || noisy_[c];
    }
    noise_draws_ = detail::NoiseDraws(study(0).imperfections.noise);
    noise_block_filled_ = false;
    measured_ = measured_ || max_delay > 0;
    noise_philox_ = PhiloxLanes(seeds.data(), detail::kNoiseStream);
    jitter_philox_ = PhiloxLanes(seeds.data(), detail::kJitterStream);
    jitter_amount_ = gather([](const Study& s) { return s.imperfections.jitter; });
    jitter_block_filled_ = false;
    ring_size_ = static_cast<std::size_t>(max_delay) + 1;
    seen_ = hwy::MakeUniqueAlignedArray<Measurement>(ring_size_);
  }

  // An exponent of the law with its tables: every lane's exponent other than 1 (which sig passes
  // through) and in make_pow_table's range takes the tables' power, one table if the lanes share
  // it, else each lane's own.
  Power<T> power_of(const T& a, PowTable& shared, LaneTables& lanes) const {
    Power<T> p{a};
    if constexpr (!T::kScalarMaths) {
      const double a0 = a.lane(0);
      if (all_of(a == a0)) {
        if (a0 != 1.0 && make_pow_table(a0, shared)) p.table = &shared;
        return p;
      }
      lanes = LaneTables{};
      std::vector<double> distinct;  // the exponents with tables, in the order met
      std::vector<PowTable> tables;
      bool any = false;
      lanes.all_tabled = true;
      for (std::size_t j = 0; j < lanes_; ++j) {
        const double aj = a.lane(j);
        auto at = std::find(distinct.begin(), distinct.end(), aj);
        if (at == distinct.end()) {  // a table made once per exponent
          PowTable t;
          if (aj != 1.0 && make_pow_table(aj, t)) {
            distinct.push_back(aj);
            tables.push_back(t);
            for (int e = 0; e < PowTable::kEntries; ++e)
              lanes.entry[e].insert(lanes.entry[e].end(), std::begin(t.entry[e]), std::end(t.entry[e]));
            at = distinct.end() - 1;
          }
        }
        const bool tabled = at != distinct.end();
        lanes.tabled[j] = tabled ? 1.0 : 0.0;
        lanes.all_tabled = lanes.all_tabled && tabled;
        if (!tabled) continue;
        any = true;
        const auto t = static_cast<std::size_t>(at - distinct.begin());
        lanes.offset[j] = static_cast<std::int64_t>(PowTable::kCells * t);
        for (int i = 0; i < PowTable::kDegree; ++i) lanes.coef[i][j] = tables[t].coef[i];
      }
      if (any) p.lanes = &lanes;
    }
    return p;
  }

  void setup_constants() {
    for (int c = 0; c < 2; ++c) {
      const auto ci = static_cast<std::size_t>(c);
      const control::Lemma4Chain& chain0 = c == 0 ? controllers_[0].chain1() : controllers_[0].chain2();
      const std::size_t stages = chain0.size();
      Chain& ch = chain_[ci];
      ch.n = stages;
      ch.shared.resize(2 * stages);  // sized once: the powers point into them
      ch.lanes.resize(2 * stages);
      using Constants = const std::vector<double>& (control::Lemma4Chain::*)() const;
      for (std::size_t i = 0; i < stages; ++i) {
        auto of = [&](Constants get) {
          return gather_lane([&](std::size_t j) {
            const control::Lemma4Chain& cj = c == 0 ? controllers_[j].chain1() : controllers_[j].chain2();
            return (cj.*get)()[i];
          });
        };
        ch.inner[i] = power_of(of(&control::Lemma4Chain::inner_exponent), ch.shared[2 * i], ch.lanes[2 * i]);
        // The first stage of a longer chain has one power (lemma4_control reads no outer[0]).
        ch.outer[i] = i == 0 && stages > 1
                          ? Power<T>{of(&control::Lemma4Chain::outer_exponent)}
                          : power_of(of(&control::Lemma4Chain::outer_exponent), ch.shared[2 * i + 1], ch.lanes[2 * i + 1]);
        ch.l[i] = of(&control::Lemma4Chain::l);
        ch.next_gain[i] = of(&control::Lemma4Chain::next_gain);
      }
    }
    for (std::size_t i = 0; i < 2; ++i) {
      tau_max_[i] = gather([i](const Study& s) { return s.tau_max[i]; });
      input_gain_[i] = gather([i](const Study& s) { return s.imperfections.input_gain[i]; });
      // Each lane's limits as the scalar path forms them, field by field.
      std::array<kernel::MetricsLimits<double>, kMaxLanes> lane;
      for (std::size_t j = 0; j < lanes_; ++j) lane[j] = detail::metrics_limits(study(j), switching_[j], i);
      const auto lim = [&](double kernel::MetricsLimits<double>::*field) {
        return gather_lane([&](std::size_t j) { return lane[j].*field; });
      };
      limits_[i] = {lim(&kernel::MetricsLimits<double>::tolerance), lim(&kernel::MetricsLimits<double>::window_start),
                    lim(&kernel::MetricsLimits<double>::sliding_band), lim(&kernel::MetricsLimits<double>::delta),
                    tau_max_[i], gather_lane([&](std::size_t j) { return lane[j].reaching ? 1.0 : 0.0; }) == 1.0};
    }
    divergence_limit_ = gather([](const Study& s) { return s.simulation.divergence_limit; });
    // Disturbances: vector sine sums where every lane's signal is one with the same number of
    // terms (lanes_structure makes it so), else each lane's own value() lane by lane.
    for (int c = 0; c < 2; ++c) {
      const auto ci = static_cast<std::size_t>(c);
      auto dist = [c](const Study& s) -> const model::Disturbance& { return c == 0 ? s.d1 : s.d2; };
      const model::Disturbance& first = dist(study(0));
      bool vector = first.is_sine_sum();
      for (std::size_t j = 1; j < count_; ++j)
        vector = vector && dist(study(j)).is_sine_sum() &&
                 dist(study(j)).amplitudes().size() == first.amplitudes().size();
      sine_sum_[ci].reset();
      if (!vector) continue;
      SineSum sum;
      sum.offset = gather([&](const Study& s) { return dist(s).offset(); });
      sum.n = first.amplitudes().size();
      sum.a = hwy::MakeUniqueAlignedArray<T>(std::max<std::size_t>(sum.n, 1));
      sum.w = hwy::MakeUniqueAlignedArray<T>(std::max<std::size_t>(sum.n, 1));
      sum.phi = hwy::MakeUniqueAlignedArray<T>(std::max<std::size_t>(sum.n, 1));
      for (std::size_t m = 0; m < sum.n; ++m) {
        sum.a[m] = gather([&](const Study& s) { return dist(s).amplitudes()[m]; });
        sum.w[m] = gather([&](const Study& s) { return dist(s).frequencies()[m]; });
        sum.phi[m] = gather([&](const Study& s) { return dist(s).phases()[m]; });
      }
      sine_sum_[ci] = std::move(sum);
    }
    // Targets: constant velocity and sinusoid in vectors; the others lane by lane.
    const model::TargetVariant& v0 = study(0).target.variant();
    if (std::holds_alternative<model::ConstantVelocityTarget>(v0)) {
      const auto cv = [](const Study& s) { return std::get<model::ConstantVelocityTarget>(s.target.variant()); };
      for (std::size_t i = 0; i < 2; ++i) {
        cv_x0_[i] = gather([&](const Study& s) { return cv(s).x0[i]; });
        cv_velocity_[i] = gather([&](const Study& s) { return cv(s).velocity[i]; });
      }
    } else if (std::holds_alternative<model::SinusoidTarget>(v0)) {
      for (std::size_t i = 0; i < 2; ++i) {
        auto of = [&](auto member) {
          return gather([&](const Study& s) { return member(std::get<model::SinusoidTarget>(s.target.variant())); });
        };
        SinusoidCoordinate& sc = sinusoid_[i];
        sc.x0 = of([i](const model::SinusoidTarget& g) { return g.x0[i]; });
        sc.c = of([i](const model::SinusoidTarget& g) { return g.c[i]; });
        sc.a = of([i](const model::SinusoidTarget& g) { return g.amplitude[i]; });
        sc.w = of([i](const model::SinusoidTarget& g) { return g.omega[i]; });
        sc.phi = of([i](const model::SinusoidTarget& g) { return g.phase[i]; });
        // As SinusoidTarget::eval: sin(phi) is read only where omega = 0.
        sc.sin_phi = of([i](const model::SinusoidTarget& g) { return g.omega[i] == 0.0 ? std::sin(g.phase[i]) : 0.0; });
        sc.cos_phi = of([i](const model::SinusoidTarget& g) { return std::cos(g.phase[i]); });
      }
    }
  }

  std::array<T, 2> disturbances_at(const T& t) const {
    std::array<T, 2> v;
    for (std::size_t c = 0; c < 2; ++c) {
      if (sine_sum_[c]) {
        const SineSum& s = *sine_sum_[c];
        v[c] = k::sine_sum(s.offset, s.n, s.a.get(), s.w.get(), s.phi.get(), t);
      } else {
        v[c] = gather_lane([&](std::size_t j) { return (c == 0 ? study(j).d1 : study(j).d2).value(t.lane(j)); });
      }
    }
    return v;
  }

  // The plant (1) with held torques (kernel::rk4_step's right-hand side).
  struct Plant {
    const Group* g;
    T tau1, tau2;
    void operator()(const std::array<T, 5>& x, std::array<T, 5>& dx, const T& t) const {
      const std::array<T, 2> d = g->disturbance(t);
      k::plant_rhs(x, dx, tau1, tau2, d[0], d[1]);
    }
  };

  struct Chain {
    Chain() = default;
    Chain(const Chain&) = delete;  // its powers point at its own tables
    Chain& operator=(const Chain&) = delete;
    std::size_t n = 0;
    std::array<Power<T>, control::Lemma4Chain::kMaxLength> inner, outer;
    std::array<T, control::Lemma4Chain::kMaxLength> l, next_gain;
    std::vector<PowTable> shared;  // stage i's inner power's tables at 2 i, its outer's at 2 i + 1
    std::vector<LaneTables> lanes;
  };

  // Theorem5Controller::sample, lane by lane: (16), (17) and (15).
  k::Output<T> law(const k::Error<T>& z, const std::array<T, 5>& x, const k::Sample<T>& ref,
                   const std::array<T, 2>& d, bool history) {
    k::Output<T> out{};
    const std::array<T, 2> z1 = {z.e1, z.ut1};
    const std::array<T, 3> z2 = {z.e2, z.xt3, z.ut2};
    const Chain& c1 = chain_[0];
    const Chain& c2 = chain_[1];
    out.tau1h = k::lemma4_control(c1.n, z1.data(), c1.inner.data(), c1.outer.data(), c1.l.data(), c1.next_gain.data());
    out.tau2h = k::lemma4_control(c2.n, z2.data(), c2.inner.data(), c2.outer.data(), c2.l.data(), c2.next_gain.data());
    k::theorem5_switching(filter_, mode_, history, period_, x, z, ref, d[0], d[1], out);
    return out;
  }

  // A trajectory row of lane 0, as the scalar path logs it.
  static void log_lane0(TrajectoryLog* log, double t, const k::Error<T>& z, const std::array<T, 5>& x,
                        const k::Sample<T>& ref, const std::array<T, 2>& d, const k::Output<T>& u,
                        const std::array<T, 2>& tau, const std::array<T, 2>& eps) {
    TrajectoryRow row{};
    row.t = t;
    row.z = {z.e1.lane(0), z.ut1.lane(0), z.e2.lane(0), z.xt3.lane(0), z.ut2.lane(0)};
    for (std::size_t c = 0; c < 5; ++c) row.x.v[c] = x[c].lane(0);
    row.ref = {ref.x1r.lane(0), ref.x2r.lane(0), ref.f1.lane(0),   ref.f2.lane(0),
               ref.df1.lane(0), ref.df2.lane(0), ref.ddf1.lane(0), ref.ddf2.lane(0)};
    row.d1 = d[0].lane(0);
    row.d2 = d[1].lane(0);
    row.u = {u.tau1.lane(0),  u.tau2.lane(0),  u.tau1h.lane(0), u.tau2h.lane(0), u.tau1r.lane(0),
             u.tau2r.lane(0), u.eps1.lane(0),  u.eps2.lane(0),  u.s1.lane(0),    u.s2.lane(0)};
    row.tau1 = tau[0].lane(0);
    row.tau2 = tau[1].lane(0);
    row.eps1 = eps[0].lane(0);
    row.eps2 = eps[1].lane(0);
    detail::emit(*log, row);
  }

  // Lane j's metrics as the scalar path's, and its summary.
  RunSummary finish_lane(const std::array<k::MetricsState<T>, 2>& m, std::size_t j, long samples,
                         double t_end, detail::Ending how) const {
    detail::MetricsStates lane;
    for (std::size_t i = 0; i < 2; ++i) {
      struct Take {
        std::size_t j;
        void operator()(const T& v, double& out) const { out = v.lane(j); }
        void operator()(const Mask& v, bool& out) const { out = v.lane(j); }
      };
      k::zip_fields(m[i], lane[i], Take{j});
    }
    RunSummary s = detail::finish_run(study(j), switching_[j], lane, samples, t_end, how);
    s.lanes = true;
    return s;
  }

  const Study* const* studies_;
  std::size_t count_, lanes_ = 1;
  std::vector<control::Theorem5Controller> controllers_;  // per lane: its gains' constants
  std::vector<detail::SwitchingOfLaw> switching_;
  std::array<Chain, 2> chain_;
  std::array<T, 2> tau_max_, input_gain_;
  std::array<k::MetricsLimits<T>, 2> limits_;
  T divergence_limit_;
  std::array<std::optional<SineSum>, 2> sine_sum_;
  std::array<T, 2> cv_x0_, cv_velocity_;
  std::array<SinusoidCoordinate, 2> sinusoid_;
  mutable k::RecentValues<std::array<T, 2>, T> recent_;

  // The run: its state, where it ends, the law's filters.
  struct Measurement {  // what the controller is handed at a sample (ScalarEngine's ControlInput)
    std::array<T, 5> x;
    k::Error<T> z;
    k::Sample<T> ref;
    std::array<T, 2> d;
  };
  RunSummary* out_ = nullptr;
  const RunControl* control_ = nullptr;
  double period_ = 0.0;
  long n_ = 0;
  k::SwitchingMode mode_{};
  std::array<T, 5> x_, x0_;
  std::array<k::Filter<T>, 2> filter_;
  std::array<bool, kMaxLanes> done_{};
  std::size_t running_ = 0;
  // Imperfections (setup_imperfections): per-lane streams, noise amplitudes, the delay's ring.
  bool jitter_ = false, measured_ = false, same_delay_ = true;
  std::array<bool, 5> noisy_{};
  std::array<T, 5> noise_;
  PhiloxLanes noise_philox_, jitter_philox_;
  detail::NoiseDraws noise_draws_{{}};
  std::array<T, 4> noise_draws_block_{};
  std::uint64_t noise_block_ = 0;
  bool noise_block_filled_ = false;
  T jitter_amount_;
  std::array<T, 4> jitter_draws_{};
  std::uint64_t jitter_block_ = 0;
  bool jitter_block_filled_ = false;
  std::array<long, kMaxLanes> delay_{};
  // The distinct delays of the group (lane 0's first) and the lanes of each (fixed arrays: a
  // std::vector of vectors need not be aligned to them).
  std::array<long, kMaxLanes> delays_{};
  std::array<Mask, kMaxLanes> delay_lanes_;
  std::size_t distinct_delays_ = 0;
  std::size_t ring_size_ = 1;
  hwy::AlignedUniquePtr<Measurement[]> seen_;
};

// Runs of one Lemma 4 chain, one per lane (simulate_chain's loop in the lanes). N >= the chain's

}  // namespace chaintune::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // CHAINTUNE_SIM_LANES_GROUP_INL_H_
