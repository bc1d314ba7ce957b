// The lanes engine's numbers (lanes.cc): Num, a vector of doubles (kWays SIMD vectors) with the
// operations the kernel of loop-inl.h uses, Mask, its comparisons' result, and the kernel
// instantiated on them (namespace k).

// Per-target include guard (Highway's convention for -inl.h headers): lanes.cc includes this
// once per SIMD target.
#if defined(CHAINTUNE_SIM_LANES_NUM_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CHAINTUNE_SIM_LANES_NUM_INL_H_
#undef CHAINTUNE_SIM_LANES_NUM_INL_H_
#else
#define CHAINTUNE_SIM_LANES_NUM_INL_H_
#endif

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "chaintune/kernel/number.h"
#include "chaintune/sim/lanes.h"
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

// The tables of a group's lanes whose exponents differ (pow_table.h): each distinct exponent's
// entries one after another (entry[e], PowTable::Entry), lane j's from offset[j], its series'
// coefficients lane by lane, and which lanes have tables (the others take sig's general power:
// a = 1, or a beyond (0, 7]).
struct LaneTables {
  std::array<std::vector<double>, PowTable::kEntries> entry;
  HWY_ALIGN std::int64_t offset[kMaxLanes] = {};
  HWY_ALIGN double coef[PowTable::kDegree][kMaxLanes] = {};
  HWY_ALIGN double tabled[kMaxLanes] = {};  // 1 or 0
  bool all_tabled = false;
};

// Whether this target takes pow-inl.h's powers: vectors with a fused multiply-add, which their
// exact products need; the others take std::pow lane by lane.
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128 || !HWY_NATIVE_FMA
constexpr bool kVectorPow = false;
#else
constexpr bool kVectorPow = true;
#endif

// An exponent of the law (kernel::lemma4_control's inner and outer powers), lane by lane, and
// its tables: one that every lane shares, or each lane's (sig(x, Power) takes the tables'
// power, the same arithmetic either way, so that a run's numbers do not depend on its group).
template <class T>
struct Power {
  T a;
  const PowTable* table = nullptr;
  const LaneTables* lanes = nullptr;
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
  friend HWY_ATTR HWY_INLINE Num sig(Num x, const Power<Num>& p) {
    if constexpr (kScalarMaths || !kVectorPow) {
      return sig(x, p.a);
    } else {
      if (p.table == nullptr && p.lanes == nullptr) return sig(x, p.a);
      const D d;
      const Num ax = abs_of(x);
      const std::array<VD, kWays> power =
          p.table ? PowFixed<kWays>(d, ax.v, *p.table) : pow_lanes(ax.v, p.a.v, *p.lanes);
      const Num tabled = of([&](std::size_t w) { return hn::CopySign(power[w], x.v[w]); });
      if (p.table || p.lanes->all_tabled) return tabled;
      return select(load(p.lanes->tabled) == 1.0, tabled, sig(x, p.a));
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
    if constexpr (kVectorPow) {
      return PowNonNegative<kWays>(D(), x, a);
    } else {
      return lanewise(Num(x), Num(a), [](double xj, double aj) { return std::pow(xj, aj); }).v;
    }
  }

  // PowFixed's arithmetic with each lane's own tables, their entries gathered.
  static HWY_ATTR std::array<VD, kWays> pow_lanes(const std::array<VD, kWays>& x, const std::array<VD, kWays>& a,
                                                   const LaneTables& t) {
    const D d;
    const hn::RebindToSigned<D> di;
    const std::size_t l = vector_lanes();
    std::array<VD, kWays> result;
    std::array<MD, kWays> fast;
    bool all_fast = true;
    for (std::size_t w = 0; w < kWays; ++w) {
      VD coef[PowTable::kDegree];
      for (int i = 0; i < PowTable::kDegree; ++i) coef[i] = hn::Load(d, t.coef[i] + w * l);
      const auto offset = hn::Load(di, t.offset + w * l);
      const auto lookup = [&](PowTable::Entry e, auto i) {
        const auto cell = hn::BitCast(di, hn::And(i, hn::Set(hn::DFromV<decltype(i)>(), 15)));
        return hn::GatherIndex(d, t.entry[e].data(), hn::Add(offset, cell));
      };
      result[w] = pow_detail::PowTablesFast(d, x[w], coef, lookup, fast[w]);
      // Lanes without tables are not this function's: their result is sig's general power.
      fast[w] = hn::Or(fast[w], hn::Eq(hn::Load(d, t.tabled + w * l), hn::Zero(d)));
      all_fast = all_fast && hn::AllTrue(d, fast[w]);
    }
    if (HWY_UNLIKELY(!all_fast))
      PowSlowLanes<kWays>(d, x, fast, [&](std::size_t w, std::size_t j) { return hn::ExtractLane(a[w], j); }, result);
    return result;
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

}  // namespace chaintune::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // CHAINTUNE_SIM_LANES_NUM_INL_H_
