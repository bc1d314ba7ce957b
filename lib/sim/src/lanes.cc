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
#include "run_metrics.h"

#include "pow-inl.h"

HWY_BEFORE_NAMESPACE();
namespace chaintune::sim::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using VD = hn::Vec<D>;
using MD = hn::Mask<D>;
// A Num holds kWays vectors: a group interleaves kWays vectors of runs, so that every operation
// has kWays independent instances and the long dependent sequences of the law (pow after pow)
// and of RK4 overlap in the CPU (one vector per Num left the cores waiting on latencies).
// The sanitizer build (-O1) keeps one: there the two ways' small functions stay calls, three
// times slower, and a lane's numbers do not depend on the ways.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kWays = 1;
#else
constexpr std::size_t kWays = 2;
#endif
constexpr std::size_t kVectorLanes = HWY_MAX_BYTES / sizeof(double);  // at most, on this target
constexpr std::size_t kMaxLanes = kWays * kVectorLanes;  // room for a group's lanes of double

// Lane j of a group is lane j % L of way j / L (L = the vector's lanes).
HWY_ATTR inline std::size_t vector_lanes() { return hn::Lanes(D()); }

// A mask of lanes: what comparisons of Num give; && || ! combine lane by lane.
struct Mask {
  std::array<MD, kWays> m;
  template <class F>
  static HWY_ATTR Mask of(F f) {
    Mask r;
    for (std::size_t w = 0; w < kWays; ++w) r.m[w] = f(w);
    return r;
  }
  friend HWY_ATTR Mask operator&&(Mask a, Mask b) { return of([&](std::size_t w) { return hn::And(a.m[w], b.m[w]); }); }
  friend HWY_ATTR Mask operator||(Mask a, Mask b) { return of([&](std::size_t w) { return hn::Or(a.m[w], b.m[w]); }); }
  friend HWY_ATTR Mask operator!(Mask a) { return of([&](std::size_t w) { return hn::Not(a.m[w]); }); }
  [[nodiscard]] HWY_ATTR bool lane(std::size_t j) const {
    const std::size_t l = vector_lanes();
    return hn::ExtractLane(hn::VecFromMask(D(), m[j / l]), j % l) != 0.0;  // all-ones bits: a NaN, != 0
  }
  [[nodiscard]] HWY_ATTR bool none() const {
    bool none = true;
    for (std::size_t w = 0; w < kWays; ++w) none = none && hn::AllFalse(D(), m[w]);
    return none;
  }
  friend HWY_ATTR bool all_of(Mask a) {
    bool all = true;
    for (std::size_t w = 0; w < kWays; ++w) all = all && hn::AllTrue(D(), a.m[w]);
    return all;
  }
};

// One double per lane, with the operations number.h lists for double (found by ADL from the
// kernel). kMaths (a LaneMaths): pow-inl.h's pow and Highway's Sin and Cos; or pow, sin and cos
// lane by lane with the C library (bit-identical with the scalar path); or that with every
// result 1 ulp larger (the loop's own sensitivity to a last-bit difference).
template <int kMaths>
struct Num {
  static constexpr bool kScalarMaths = kMaths != static_cast<int>(LaneMaths::kVector);
  static constexpr double kNudge = kMaths == static_cast<int>(LaneMaths::kScalarNudged) ? 0x1p-52 : 0.0;
  std::array<VD, kWays> v;
  HWY_ATTR Num() { v.fill(hn::Zero(D())); }
  HWY_ATTR Num(double x) { v.fill(hn::Set(D(), x)); }  // NOLINT: implicit, so that T op double reads as in the kernel
  HWY_ATTR explicit Num(const std::array<VD, kWays>& x) : v(x) {}

  // The lanes of a group: kWays vectors.
  [[nodiscard]] static HWY_ATTR std::size_t lanes() { return kWays * vector_lanes(); }
  // From and to kMaxLanes-aligned arrays of lanes() doubles.
  static HWY_ATTR Num load(const double* p) {
    return of([&](std::size_t w) { return hn::Load(D(), p + w * vector_lanes()); });
  }
  HWY_ATTR void store(double* p) const {
    for (std::size_t w = 0; w < kWays; ++w) hn::Store(v[w], D(), p + w * vector_lanes());
  }
  [[nodiscard]] HWY_ATTR double lane(std::size_t j) const {
    const std::size_t l = vector_lanes();
    return hn::ExtractLane(v[j / l], j % l);
  }

  template <class F>
  static HWY_ATTR Num of(F f) {
    std::array<VD, kWays> r;
    for (std::size_t w = 0; w < kWays; ++w) r[w] = f(w);
    return Num(r);
  }
  friend HWY_ATTR Num operator+(Num a, Num b) { return of([&](std::size_t w) { return hn::Add(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Num operator-(Num a, Num b) { return of([&](std::size_t w) { return hn::Sub(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Num operator*(Num a, Num b) { return of([&](std::size_t w) { return hn::Mul(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Num operator/(Num a, Num b) { return of([&](std::size_t w) { return hn::Div(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Num operator-(Num a) { return of([&](std::size_t w) { return hn::Neg(a.v[w]); }); }
  friend HWY_ATTR Mask operator<(Num a, Num b) { return Mask::of([&](std::size_t w) { return hn::Lt(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Mask operator<=(Num a, Num b) { return Mask::of([&](std::size_t w) { return hn::Le(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Mask operator>(Num a, Num b) { return Mask::of([&](std::size_t w) { return hn::Gt(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Mask operator>=(Num a, Num b) { return Mask::of([&](std::size_t w) { return hn::Ge(a.v[w], b.v[w]); }); }
  friend HWY_ATTR Mask operator==(Num a, Num b) { return Mask::of([&](std::size_t w) { return hn::Eq(a.v[w], b.v[w]); }); }

  friend HWY_ATTR Num select(Mask m, Num a, Num b) {
    return of([&](std::size_t w) { return hn::IfThenElse(m.m[w], a.v[w], b.v[w]); });
  }
  friend HWY_ATTR Num abs_of(Num a) { return of([&](std::size_t w) { return hn::Abs(a.v[w]); }); }
  // std::max and std::min lane by lane ((a < b) ? b : a), NaN included.
  friend HWY_ATTR Num max_of(Num a, Num b) { return select(a < b, b, a); }
  friend HWY_ATTR Num min_of(Num a, Num b) { return select(b < a, b, a); }
  friend HWY_ATTR Mask is_finite(Num a) { return Mask::of([&](std::size_t w) { return hn::IsFinite(a.v[w]); }); }
  // math.h's sgn, sat1 and clamp_abs, with masks for its branches.
  friend HWY_ATTR Num sgn(Num x) { return select(x > 0.0, Num(1.0), Num(0.0)) - select(x < 0.0, Num(1.0), Num(0.0)); }
  friend HWY_ATTR Num sat1(Num x) { return select(x > 1.0, Num(1.0), select(x < -1.0, Num(-1.0), x)); }
  friend HWY_ATTR Num clamp_abs(Num x, Num limit) {
    return select(x > limit, limit, select(x < -limit, -limit, x));
  }
  // sig(x)^a = sign(x) |x|^a: exactly 0 at x = 0 and odd (the sign copied from x), x itself for
  // a = 1, as math.h's sig.
  friend HWY_ATTR HWY_INLINE Num sig(Num x, Num a) {
    if constexpr (kScalarMaths) {
      return lanewise(x, a, [](double xj, double aj) {
        return aj == 1.0 ? xj : chaintune::sig(xj, aj) * (1.0 + kNudge);
      });
    } else {
      const D d;
      const Mask linear = a == 1.0;
      if (all_of(linear)) return x;  // a = 1 in every lane (as beta_0 e_1 is by (11)): no power
      const Num ax = abs_of(x);
      const std::array<VD, kWays> power = pow_of(ax.v, a.v);
      return of([&](std::size_t w) {
        const VD odd = hn::CopySign(hn::IfThenZeroElse(hn::Eq(ax.v[w], hn::Zero(d)), power[w]), x.v[w]);
        return hn::IfThenElse(linear.m[w], x.v[w], odd);
      });
    }
  }
  friend HWY_ATTR Num sin_of(Num x) {
    if constexpr (kScalarMaths) {
      return lanewise(x, x, [](double xj, double) { return std::sin(xj) * (1.0 + kNudge); });
    } else {
      return of([&](std::size_t w) { return hn::Sin(D(), x.v[w]); });
    }
  }
  friend HWY_ATTR Num cos_of(Num x) {
    if constexpr (kScalarMaths) {
      return lanewise(x, x, [](double xj, double) { return std::cos(xj) * (1.0 + kNudge); });
    } else {
      return of([&](std::size_t w) { return hn::Cos(D(), x.v[w]); });
    }
  }

 private:
  // |x|^a for x >= 0: pow-inl.h's PowNonNegative (its error bound is stated there) on every
  // way at once; std::pow lane by lane on the targets without vectors or without a fused
  // multiply-add (SSE4), which PowNonNegative's exact products need.
  static HWY_ATTR std::array<VD, kWays> pow_of(const std::array<VD, kWays>& x, const std::array<VD, kWays>& a) {
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128 || !HWY_NATIVE_FMA
    return lanewise(Num(x), Num(a), [](double xj, double aj) { return std::pow(xj, aj); }).v;
#else
    return PowNonNegative<kWays>(D(), x, a);
#endif
  }

  template <class F>
  static HWY_ATTR Num lanewise(Num a, Num b, F f) {
    HWY_ALIGN double pa[kMaxLanes], pb[kMaxLanes];
    a.store(pa);
    b.store(pb);
    for (std::size_t j = 0; j < lanes(); ++j) pa[j] = f(pa[j], pb[j]);
    return load(pa);
  }
};

namespace k {
#include "chaintune/kernel/loop-inl.h"
}  // namespace k

// Random123's philox4x64 (10 rounds) in every lane at once, bit for bit: lane j's key is
// (seed_j, stream), the counter (c0, c1, 0, 0) is the same in every lane. A lane's Philox call
// costs as much as a fifth of its closed-loop step on the scalar path; here eight share one.
class PhiloxLanes {
 public:
  using DU = hn::RebindToUnsigned<D>;
  using VU = hn::Vec<DU>;

  PhiloxLanes() = default;
  HWY_ATTR PhiloxLanes(const std::uint64_t* seeds, std::uint64_t stream) : stream_(stream) {
    for (std::size_t w = 0; w < kWays; ++w) seed_[w] = hn::LoadU(DU(), seeds + w * vector_lanes());
  }

  // The four outputs of block (c0, c1) as uniform draws in [-1, 1]: 2 u01(out_i) - 1, as
  // ImperfectionStream::symmetric forms them (T: a Num; its ways computed side by side).
  template <class T>
  HWY_ATTR std::array<T, 4> symmetric(std::uint64_t c0, std::uint64_t c1) const {
    const DU du;
    std::array<std::array<VU, 4>, kWays> c;
    std::array<VU, kWays> k0 = seed_;
    VU k1 = hn::Set(du, stream_);
    for (std::size_t w = 0; w < kWays; ++w) c[w] = {hn::Set(du, c0), hn::Set(du, c1), hn::Zero(du), hn::Zero(du)};
    for (int round = 0; round < 10; ++round) {
      if (round > 0) {
        for (VU& k : k0) k = hn::Add(k, hn::Set(du, 0x9E3779B97F4A7C15ULL));  // PHILOX_W64_0
        k1 = hn::Add(k1, hn::Set(du, 0xBB67AE8584CAA73BULL));                 // PHILOX_W64_1
      }
      for (std::size_t w = 0; w < kWays; ++w) {
        std::array<VU, 4>& cw = c[w];
        VU hi0, hi1;
        const VU lo0 = mulhilo(0xD2E7470EE14C6C93ULL, cw[0], hi0);  // PHILOX_M4x64_0
        const VU lo1 = mulhilo(0xCA5A826395121157ULL, cw[2], hi1);  // PHILOX_M4x64_1
        cw = {hn::Xor(hn::Xor(hi1, cw[1]), k0[w]), lo1, hn::Xor(hn::Xor(hi0, cw[3]), k1), lo0};
      }
    }
    std::array<T, 4> out;
    for (std::size_t i = 0; i < 4; ++i) out[i] = T::of([&](std::size_t w) { return symmetric_of(c[w][i]); });
    return out;
  }

 private:
  // The 128-bit product of a constant and each lane: its low half, and its high half in `hi`
  // (32-bit halves multiplied as 64-bit products, carries gathered).
  static HWY_ATTR VU mulhilo(std::uint64_t m, VU x, VU& hi) {
    const DU du;
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128
    HWY_ALIGN std::uint64_t v[kMaxLanes], h[kMaxLanes];
    hn::Store(x, du, v);
    for (std::size_t j = 0; j < hn::Lanes(du); ++j) {
      __extension__ using u128 = unsigned __int128;  // GCC's 128-bit integer (a product's high half)
      const u128 p = static_cast<u128>(m) * v[j];
      h[j] = static_cast<std::uint64_t>(p >> 64);
      v[j] = static_cast<std::uint64_t>(p);
    }
    hi = hn::Load(du, h);
    return hn::Load(du, v);
#else
    const hn::Repartition<std::uint32_t, DU> d32;
    const VU mask = hn::Set(du, 0xFFFFFFFFULL);
    const VU m_lo = hn::Set(du, m & 0xFFFFFFFFULL), m_hi = hn::Set(du, m >> 32);
    const VU x_hi = hn::ShiftRight<32>(x);
    const auto mul32 = [&](VU a, VU b) { return hn::MulEven(hn::BitCast(d32, a), hn::BitCast(d32, b)); };
    const VU ll = mul32(x, m_lo), lh = mul32(x, m_hi), hl = mul32(x_hi, m_lo), hh = mul32(x_hi, m_hi);
    const VU t = hn::Add(hl, hn::ShiftRight<32>(ll));
    const VU u = hn::Add(lh, hn::And(t, mask));
    hi = hn::Add(hn::Add(hh, hn::ShiftRight<32>(t)), hn::ShiftRight<32>(u));
    return hn::Or(hn::ShiftLeft<32>(u), hn::And(ll, mask));
#endif
  }
  // 2 u01(x) - 1 with Random123's u01 (x 2^-64 + 2^-65); the conversion to double rounds to
  // nearest, as a scalar one does (lane by lane where the target has no exact vector form).
  static HWY_ATTR VD symmetric_of(VU x) {
    const D d;
#if HWY_TARGET <= HWY_AVX3
    const VD converted = hn::ConvertTo(d, x);  // vcvtuqq2pd: round to nearest
#else
    HWY_ALIGN std::uint64_t v[kMaxLanes];
    HWY_ALIGN double f[kMaxLanes];
    hn::Store(x, DU(), v);
    for (std::size_t j = 0; j < hn::Lanes(d); ++j) f[j] = static_cast<double>(v[j]);
    const VD converted = hn::Load(d, f);
#endif
    constexpr double kFactor = 1.0 / 18446744073709551616.0, kHalf = 0.5 * kFactor;
    const VD u = hn::Add(hn::Mul(converted, hn::Set(d, kFactor)), hn::Set(d, kHalf));
    return hn::Sub(hn::Mul(hn::Set(d, 2.0), u), hn::Set(d, 1.0));
  }

  std::array<VU, kWays> seed_;
  std::uint64_t stream_ = 0;
};

// A group of runs, one per lane: lane j runs studies[j]; lanes past the last study repeat the
// first one and are discarded.
template <int kMaths>
class Group {
 public:
  using T = Num<kMaths>;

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
    // into the lanes of that delay (a gather per field is slower on this machine's cores).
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

  void setup_constants() {
    for (int c = 0; c < 2; ++c) {
      const auto ci = static_cast<std::size_t>(c);
      const control::Lemma4Chain& chain0 = c == 0 ? controllers_[0].chain1() : controllers_[0].chain2();
      const std::size_t stages = chain0.size();
      Chain& ch = chain_[ci];
      ch.n = stages;
      using Constants = const std::vector<double>& (control::Lemma4Chain::*)() const;
      for (std::size_t i = 0; i < stages; ++i) {
        auto of = [&](Constants get) {
          return gather_lane([&](std::size_t j) {
            const control::Lemma4Chain& cj = c == 0 ? controllers_[j].chain1() : controllers_[j].chain2();
            return (cj.*get)()[i];
          });
        };
        ch.beta[i] = of(&control::Lemma4Chain::beta);
        ch.exponent[i] = of(&control::Lemma4Chain::exponent);
        ch.l[i] = of(&control::Lemma4Chain::l);
        ch.next_exponent[i] = of(&control::Lemma4Chain::next_exponent);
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
    std::size_t n = 0;
    std::array<T, control::Lemma4Chain::kMaxLength> beta, exponent, l, next_exponent, next_gain;
  };

  // Theorem5Controller::sample, lane by lane: (16), (17) and (15).
  k::Output<T> law(const k::Error<T>& z, const std::array<T, 5>& x, const k::Sample<T>& ref,
                   const std::array<T, 2>& d, bool history) {
    k::Output<T> out{};
    const std::array<T, 2> z1 = {z.e1, z.ut1};
    const std::array<T, 3> z2 = {z.e2, z.xt3, z.ut2};
    const Chain& c1 = chain_[0];
    const Chain& c2 = chain_[1];
    out.tau1h = k::lemma4_control(c1.n, z1.data(), c1.beta.data(), c1.exponent.data(), c1.l.data(),
                                  c1.next_exponent.data(), c1.next_gain.data());
    out.tau2h = k::lemma4_control(c2.n, z2.data(), c2.beta.data(), c2.exponent.data(), c2.l.data(),
                                  c2.next_exponent.data(), c2.next_gain.data());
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
// length: the components past it stay 0, as in simulate_chain's ChainVector.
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
  std::array<T, control::Lemma4Chain::kMaxLength> beta, exponent, l, next_exponent, next_gain, inv_r;
  for (std::size_t i = 0; i < n; ++i) {
    beta[i] = T(chain.beta()[i]);
    exponent[i] = T(chain.exponent()[i]);
    l[i] = T(chain.l()[i]);
    next_exponent[i] = T(chain.next_exponent()[i]);
    next_gain[i] = T(chain.next_gain()[i]);
    inv_r[i] = T(1.0 / chain.r()[i]);
  }
  const auto control_of = [&](const std::array<T, N>& z) {
    return k::lemma4_control(n, z.data(), beta.data(), exponent.data(), l.data(), next_exponent.data(),
                             next_gain.data());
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
