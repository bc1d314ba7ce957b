// A summary-only run allocates nothing per step: its allocation count does not grow with the
// number of steps. The global operator new is replaced in this binary to count.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "chaintune/sim/simulator.h"

namespace {
std::atomic<long> g_allocations{0};
}

// The replaced operator new is malloc, so the replaced delete is free; GCC 12 cannot see that
// pairing through inlining and warns (-Wmismatched-new-delete).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace chaintune::sim {
namespace {

long allocations_for(Study s, double horizon) {
  s.simulation.horizon = horizon;
  const long before = g_allocations.load();
  const RunSummary r = simulate(s);
  EXPECT_GT(r.samples, 0);
  return g_allocations.load() - before;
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
