// Philox in the lanes (lanes.cc): the noise and jitter draws of a group's runs, every lane at once.

// Per-target include guard (Highway's convention for -inl.h headers): lanes.cc includes this
// once per SIMD target.
#if defined(CHAINTUNE_SIM_LANES_PHILOX_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CHAINTUNE_SIM_LANES_PHILOX_INL_H_
#undef CHAINTUNE_SIM_LANES_PHILOX_INL_H_
#else
#define CHAINTUNE_SIM_LANES_PHILOX_INL_H_
#endif

#include <hwy/highway.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "lanes_num-inl.h"

HWY_BEFORE_NAMESPACE();
namespace chaintune::sim::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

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

}  // namespace chaintune::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // CHAINTUNE_SIM_LANES_PHILOX_INL_H_
