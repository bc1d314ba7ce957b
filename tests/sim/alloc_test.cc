// A summary-only run allocates nothing per step: its allocation count does not grow with the
// number of steps. Every allocation is counted: malloc and its family are replaced in this
// binary (forwarding to glibc's own), so operator new in all its forms, aligned new and
// Highway's aligned arrays (malloc underneath) all pass through the counter. Under
// AddressSanitizer, whose runtime owns malloc, the operator new family is replaced instead
// (Highway's arrays are then not seen; the Release run of this test sees them).

#include <gtest/gtest.h>
#include <hwy/aligned_allocator.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#include "chaintune/sim/simulator.h"

namespace {
std::atomic<long> g_allocations{0};
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSeesMalloc = false;
// The replaced operator new is malloc, so the replaced delete is free; GCC 12 cannot see that
// pairing through inlining and warns (-Wmismatched-new-delete).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al) {
  ++g_allocations;
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(al), (n + static_cast<std::size_t>(al) - 1) /
                                                                    static_cast<std::size_t>(al) *
                                                                    static_cast<std::size_t>(al)))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#else
constexpr bool kSeesMalloc = true;
// glibc's allocator under its own names; free needs no counting.
extern "C" void* __libc_malloc(std::size_t);               // NOLINT: glibc's
extern "C" void* __libc_calloc(std::size_t, std::size_t);  // NOLINT: glibc's
extern "C" void* __libc_realloc(void*, std::size_t);       // NOLINT: glibc's
extern "C" void* __libc_memalign(std::size_t, std::size_t);  // NOLINT: glibc's
extern "C" {
void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  ++g_allocations;
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  ++g_allocations;
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  ++g_allocations;
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  ++g_allocations;
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  ++g_allocations;
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : ENOMEM;
}
}
#endif

namespace chaintune::sim {
namespace {

long allocations_for(Study s, double horizon) {
  s.simulation.horizon = horizon;
  const long before = g_allocations.load();
  const RunSummary r = simulate(s);
  EXPECT_GT(r.samples, 0);
  return g_allocations.load() - before;
}

// Where the allocations below go, so that the compiler cannot elide them.
void* volatile g_kept = nullptr;

TEST(SummaryOnlyRun, TheCounterSeesEveryKindOfAllocation) {
  const auto counted = [](auto make) {
    const long before = g_allocations.load();
    make();
    return g_allocations.load() - before;
  };
  struct alignas(64) Wide {
    double v[8];
  };
  EXPECT_GE(counted([] {
              auto* p = new double(1.0);
              g_kept = p;
              delete p;
            }),
            1);
  EXPECT_GE(counted([] {
              auto* p = new Wide{};  // aligned new
              g_kept = p;
              delete p;
            }),
            1);
  if (kSeesMalloc) {
    EXPECT_GE(counted([] {
                auto a = hwy::MakeUniqueAlignedArray<double>(16);  // Highway's arrays
                g_kept = a.get();
              }),
              1);
    EXPECT_GE(counted([] {
                void* p = std::malloc(8);
                g_kept = p;
                std::free(p);
              }),
              1);
  }
}

TEST(SummaryOnlyRun, AllocationsDoNotGrowWithSteps) {
  // Both engines, pinned (auto would choose for the test), with and without imperfections (the
  // delay's ring is allocated once, before the loop).
  for (Engine engine : {Engine::kScalar, Engine::kLanes})
  for (bool imperfect : {false, true})
  for (Integrator integ : {Integrator::kRk4, Integrator::kDopri5}) {
    for (Mode mode : {Mode::kSampled, Mode::kContinuous}) {
      if (engine == Engine::kLanes && (integ != Integrator::kRk4 || mode != Mode::kSampled)) continue;
      if (imperfect && mode != Mode::kSampled) continue;
      SCOPED_TRACE(std::string(engine == Engine::kLanes ? "lanes" : "scalar") + (imperfect ? ", imperfect" : ""));
      Study s;
      s.simulation.engine = engine;
      if (imperfect) {
        s.imperfections.noise = {1e-3, 1e-3, 0.0, 0.0, 1e-3};
        s.imperfections.jitter = 0.1;
        s.imperfections.delay_periods = 2;
        s.imperfections.input_gain = {0.9, 1.1};
      }
      model::SlopeLimitedDisturbance d;
      d.switch_times = {1.0, 2.0, 3.0};
      s.d1 = model::Disturbance(d);
      model::NoiseDisturbance noise;
      noise.channel = 2;
      s.d2 = model::Disturbance(noise);
      s.simulation.integrator = integ;
      s.simulation.mode = mode;
      const long short_run = allocations_for(s, 1.0);
      const long long_run = allocations_for(s, 10.0);
      EXPECT_EQ(short_run, long_run);  // 9x the steps, not one allocation more
      EXPECT_GT(short_run, 0);         // the counter works: the per-run controller clone
    }
  }
}

}  // namespace
}  // namespace chaintune::sim
