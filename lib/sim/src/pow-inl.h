// x^a for x >= 0 in every lane at once, inlined into the lanes engine (lanes.cc) and written
// with Highway's operations only: ln x as an unevaluated double-double (no table), a x in double-
// double, then e^y with Highway's exp polynomial and one correction for y's low part. Lanes the
// fast path does not cover (x subnormal, infinite or NaN, a result outside [2^-1021, 2^1023],
// x = 0 with a <= 0) take std::pow, so every input gives std::pow's value class.
//
// Error (docs/simulation.md, "The lanes' pow"): ln x is within about 2^-59 absolute of the
// true value for every normal x (the argument is reduced to m in [sqrt(1/2), sqrt(2)), where
// s = (m - 1) / (m + 1) is formed as s_hi + s_lo and ln m = 2 s + s R(s^2) with fdlibm's
// minimax R, |error| < 2^-58.45); so a ln x errs by about |a| 2^-59 absolute, which is a relative
// error of the result of that size, independent of |a ln x|. The exponential of the high part
// is Highway's (at most 1 ulp, its documentation). Measured against long double powl: at most
// 1.5 ulp (tests/sim/lanes_test.cc asserts 2 ulp on 10^6 random pairs and the edges), where
// exp(a log x) in plain double errs by up to |a ln x| ulp (up to 70 on the committed studies).

// Per-target include guard (Highway's convention for -inl.h headers).
#if defined(CHAINTUNE_SIM_POW_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CHAINTUNE_SIM_POW_INL_H_
#undef CHAINTUNE_SIM_POW_INL_H_
#else
#define CHAINTUNE_SIM_POW_INL_H_
#endif

#include <hwy/highway.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "pow_table.h"

HWY_BEFORE_NAMESPACE();
namespace chaintune::sim::HWY_NAMESPACE {
namespace pow_detail {
namespace hn = hwy::HWY_NAMESPACE;

// e^r - 1 - r for |r| <= ln(2) / 2: Highway's ExpImpl<double>::ExpPoly coefficients (Estrin).
template <class D, class V = hn::Vec<D>>
HWY_INLINE V ExpPolyTail(D d, V r) {
  const auto c = [d](double v) { return hn::Set(d, v); };
  const V r2 = hn::Mul(r, r), r4 = hn::Mul(r2, r2), r8 = hn::Mul(r4, r4);
  const V p01 = hn::MulAdd(r, c(+0.166666666666666851703837), c(+0.5));
  const V p23 = hn::MulAdd(r, c(+0.00833333333331652721664984), c(+0.0416666666666665047591422));
  const V p45 = hn::MulAdd(r, c(+0.000198412698960509205564975), c(+0.00138888888889774492207962));
  const V p67 = hn::MulAdd(r, c(+2.75572362911928827629423e-6), c(+2.4801587159235472998791e-5));
  const V p89 = hn::MulAdd(r, c(+2.51112930892876518610661e-8), c(+2.75573911234900471893338e-7));
  const V p03 = hn::MulAdd(r2, p23, p01);
  const V p47 = hn::MulAdd(r2, p67, p45);
  const V p810 = hn::MulAdd(r2, c(+2.08860621107283687536341e-9), p89);
  const V p = hn::MulAdd(r8, p810, hn::MulAdd(r4, p47, p03));
  return hn::Mul(p, r2);
}

// The fast path of x^a, and in `fast` the lanes it covers.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V PowFast(D d, V x, V a, hn::Mask<D>& fast) {
  const hn::RebindToSigned<D> di;
  using VI = hn::Vec<decltype(di)>;
  const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);

  // x = 2^k m with m in [sqrt(1/2), sqrt(2)): k from the bits of x over those of sqrt(1/2).
  const VI bits = hn::BitCast(di, x);
  const VI k = hn::ShiftRight<52>(hn::Sub(bits, hn::Set(di, 0x3fe6a09e667f3bcdLL)));
  const V m = hn::BitCast(d, hn::Sub(bits, hn::ShiftLeft<52>(k)));
  const V kf = hn::ConvertTo(d, k);

  // s = f / (2 + f) with f = m - 1 (exact): s_hi + s_lo, the denominator as den + den_lo.
  const V f = hn::Sub(m, one);
  const V den = hn::Add(two, f);
  const V den_lo = hn::Sub(f, hn::Sub(den, two));
  const V inv = hn::Div(one, den);
  const V s = hn::Mul(f, inv);
  const V s_lo = hn::Mul(hn::NegMulAdd(s, den_lo, hn::NegMulAdd(s, den, f)), inv);

  // ln m = 2 s + s R(s^2), R = Lg1 z + ... + Lg7 z^7 (fdlibm's e_log.c, |error| < 2^-58.45).
  const V z = hn::Mul(s, s);
  const V z2 = hn::Mul(z, z);
  const auto c = [d](double v) { return hn::Set(d, v); };
  const V odd = hn::MulAdd(z2, hn::MulAdd(z2, hn::MulAdd(z2, c(1.479819860511658591e-01), c(1.818357216161805012e-01)),
                                          c(2.857142874366239149e-01)),
                           c(6.666666666666735130e-01));
  const V even = hn::MulAdd(z2, hn::MulAdd(z2, c(1.531383769920937332e-01), c(2.222219843214978396e-01)),
                            c(3.999999999940941908e-01));
  const V r = hn::Mul(z, hn::MulAdd(z, even, odd));
  const V lm_hi = hn::Add(s, s);
  const V lm_lo = hn::MulAdd(s, r, hn::Add(s_lo, s_lo));

  // ln x = k ln2_hi + 2 s (exact Fast2Sum: |k ln2_hi| >= 0.69 > |2 s|, or k = 0) + the rest,
  // renormalised to H + L.
  const V k_ln2 = hn::Mul(kf, c(6.93147180369123816490e-01));  // ln2_hi: k ln2_hi is exact
  const V sum = hn::Add(k_ln2, lm_hi);
  const V rest = hn::MulAdd(kf, c(1.90821492927058770002e-10), hn::Add(hn::Sub(lm_hi, hn::Sub(sum, k_ln2)), lm_lo));
  const V H = hn::Add(sum, rest);
  const V L = hn::Sub(rest, hn::Sub(H, sum));

  // y = a ln x = y_hi + y_lo (the product's error from one fused multiply-add).
  const V y = hn::Mul(a, H);
  const V y_lo = hn::MulAdd(a, L, hn::MulSub(a, H, y));

  // e^y = 2^q e^t with t = y - q ln 2 (Cody-Waite, Highway's two parts of ln 2), times 1 + y_lo.
  const V q = hn::Round(hn::Mul(y, c(1.4426950408889634074)));
  V t = hn::MulAdd(q, c(-0.6931471805596629565116018), y);
  t = hn::MulAdd(q, c(-0.28235290563031577122588448175e-12), t);
  const V e = hn::Add(hn::Add(t, pow_detail::ExpPolyTail(d, t)), one);  // e^t in [0.7, 1.42]
  const V scaled = hn::BitCast(d, hn::Add(hn::BitCast(di, e), hn::ShiftLeft<52>(hn::ConvertTo(di, q))));
  V result = hn::MulAdd(scaled, y_lo, scaled);

  // The fast path's domain: x normal and finite (or 0 with a > 0, which gives 0), and e^y with
  // 2^q a normal number (|y| <= 708, a margin of 0.39 below where 2^q e^t leaves the normal range).
  const V x_ok_lo = c(2.2250738585072014e-308);  // DBL_MIN
  const auto zero = hn::And(hn::Eq(x, hn::Zero(d)), hn::Gt(a, hn::Zero(d)));
  const auto normal = hn::And(hn::Ge(x, x_ok_lo), hn::Le(x, c(1.7976931348623157e308)));
  const auto in_range = hn::Le(hn::Abs(y), c(708.0));
  fast = hn::Or(zero, hn::And(normal, in_range));
  return hn::IfThenZeroElse(zero, result);
}

// The fast path of x^a from tables (pow_table.h), and in `fast` the lanes it covers: x = 0
// (giving 0; a > 0) and normal x in [2^-128 0.6875, 2^128 0.6875). `coef` holds binom(a, i)
// lane by lane, and lookup(e, i) gives the entry i & 15 of a lane's table e (PowTable::Entry): one exponent's, or each lane's own; the arithmetic is the
// same, so a lane's power does not depend on its neighbours'.
template <class D, class Lookup, class V = hn::Vec<D>>
HWY_INLINE V PowTablesFast(D d, V x, const V* coef, Lookup&& lookup, hn::Mask<D>& fast) {
  const hn::RebindToUnsigned<D> du;
  const auto u = hn::Sub(hn::BitCast(du, x), hn::Set(du, PowTable::kBaseBits));  // (k + 128) 2^52 + m's bits
  const V m = hn::BitCast(d, hn::Add(hn::And(u, hn::Set(du, (std::uint64_t{1} << 52) - 1)),
                                     hn::Set(du, PowTable::kOffBits)));
  const auto cell = hn::ShiftRight<48>(u);  // low four bits: j
  const auto k_lo = hn::ShiftRight<52>(u);  // low four bits: (k + 128) % 16
  const auto k_hi = hn::ShiftRight<56>(u);  // (k + 128) / 16, in [0, 16) on the fast path

  // r = m invc_j - 1 (one rounding), (1 + r)^a - 1 = r Q(r) with Q of degree 8 (Estrin).
  const V r = hn::MulSub(m, lookup(PowTable::kInvc, cell), hn::Set(d, 1.0));
  const V r2 = hn::Mul(r, r), r4 = hn::Mul(r2, r2), r8 = hn::Mul(r4, r4);
  const V p12 = hn::MulAdd(r, coef[1], coef[0]);
  const V p34 = hn::MulAdd(r, coef[3], coef[2]);
  const V p56 = hn::MulAdd(r, coef[5], coef[4]);
  const V p78 = hn::MulAdd(r, coef[7], coef[6]);
  const V q = hn::MulAdd(r8, coef[8], hn::MulAdd(r4, hn::MulAdd(r2, p78, p56), hn::MulAdd(r2, p34, p12)));
  const V scale = lookup(PowTable::kScale, cell);
  const V m_a = hn::MulAdd(scale, hn::Mul(r, q), scale);  // c_j^a (1 + r)^a
  const V two_ak = hn::Mul(lookup(PowTable::kTwoHi, k_hi), lookup(PowTable::kTwoLo, k_lo));
  const V result = hn::Mul(two_ak, m_a);

  const auto zero = hn::Eq(x, hn::Zero(d));
  fast = hn::Or(zero, hn::RebindMask(d, hn::Eq(hn::ShiftRight<60>(u), hn::Zero(du))));
  return hn::IfThenZeroElse(zero, result);
}

// table[i & 15] in every lane: one two-source permute on AVX-512 (eight lanes, the table's two
// vectors in registers), a gather elsewhere.
template <class D, class VU, class V = hn::Vec<D>>
HWY_INLINE V Lookup16(D d, const double* HWY_RESTRICT table, VU i) {
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  if constexpr (hn::MaxLanes(D()) == 8) {
    // vpermt2pd reads the index's low four bits (Highway 1.0 has no two-table lookup).
    return V{_mm512_permutex2var_pd(hn::Load(d, table).raw, i.raw, hn::Load(d, table + 8).raw)};
  }
#endif
  const hn::RebindToSigned<D> di;
  return hn::GatherIndex(d, table, hn::BitCast(di, hn::And(i, hn::Set(hn::DFromV<VU>(), 15))));
}

}  // namespace pow_detail

// Lanes beyond the fast path: std::pow, lane by lane, with the lane's exponent.
template <std::size_t W, class D, class V, class M, class A>
HWY_NOINLINE void PowSlowLanes(D d, const std::array<V, W>& x, const std::array<M, W>& fast, A&& exponent,
                               std::array<V, W>& result) {
  namespace hn = hwy::HWY_NAMESPACE;
  constexpr std::size_t kMost = HWY_MAX_BYTES / sizeof(double);
  HWY_ALIGN double xs[kMost], rs[kMost], fs[kMost];
  for (std::size_t w = 0; w < W; ++w) {
    hn::Store(x[w], d, xs);
    hn::Store(result[w], d, rs);
    hn::Store(hn::IfThenElseZero(fast[w], hn::Set(d, 1.0)), d, fs);
    for (std::size_t j = 0; j < hn::Lanes(d); ++j)
      if (fs[j] == 0.0) rs[j] = std::pow(xs[j], exponent(w, j));
    result[w] = hn::Load(d, rs);
  }
}

// x^a, lane by lane, for W vectors at once (x >= 0 or NaN; any a): the W computations are
// independent, so that their latencies overlap. See the head of this file for its error.
template <std::size_t W, class D, class V = hwy::HWY_NAMESPACE::Vec<D>>
HWY_INLINE std::array<V, W> PowNonNegative(D d, const std::array<V, W>& x, const std::array<V, W>& a) {
  namespace hn = hwy::HWY_NAMESPACE;
  std::array<V, W> result;
  std::array<hn::Mask<D>, W> fast;
  bool all_fast = true;
  for (std::size_t w = 0; w < W; ++w) result[w] = pow_detail::PowFast(d, x[w], a[w], fast[w]);
  for (std::size_t w = 0; w < W; ++w) all_fast = all_fast && hn::AllTrue(d, fast[w]);
  if (HWY_UNLIKELY(!all_fast))
    PowSlowLanes<W>(d, x, fast, [&](std::size_t w, std::size_t j) { return hn::ExtractLane(a[w], j); }, result);
  return result;
}

// x^a for x >= 0 or NaN and the one exponent of `tab`, lane by lane, W vectors at once: the
// tables' fast path (within 4 ulp: the head of pow_table.h and docs/simulation.md), std::pow
// for the lanes beyond it.
template <std::size_t W, class D, class V = hwy::HWY_NAMESPACE::Vec<D>>
HWY_INLINE std::array<V, W> PowFixed(D d, const std::array<V, W>& x, const PowTable& tab) {
  namespace hn = hwy::HWY_NAMESPACE;
  V coef[PowTable::kDegree];
  for (int i = 0; i < PowTable::kDegree; ++i) coef[i] = hn::Set(d, tab.coef[i]);
  const auto lookup = [&](PowTable::Entry e, auto i) { return pow_detail::Lookup16(d, tab.entry[e], i); };
  std::array<V, W> result;
  std::array<hn::Mask<D>, W> fast;
  bool all_fast = true;
  for (std::size_t w = 0; w < W; ++w) result[w] = pow_detail::PowTablesFast(d, x[w], coef, lookup, fast[w]);
  for (std::size_t w = 0; w < W; ++w) all_fast = all_fast && hn::AllTrue(d, fast[w]);
  if (HWY_UNLIKELY(!all_fast)) PowSlowLanes<W>(d, x, fast, [&](std::size_t, std::size_t) { return tab.a; }, result);
  return result;
}

}  // namespace chaintune::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // CHAINTUNE_SIM_POW_INL_H_
