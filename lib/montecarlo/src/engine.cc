#include "chaintune/core/threads.h"
#include "chaintune/montecarlo/engine.h"

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <iterator>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>

#include "chaintune/core/error.h"
#include "chaintune/sim/batch.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::montecarlo {

namespace {

constexpr std::uint64_t kMonteCarloStream = 0x6d6f6e7465ULL;  // "monte"
// Samples simulated as one batch (whole chunks; one chunk when a chunk is larger).
constexpr long kWindowSamples = 8192;

// Standard normal quantile.
double probit(double u) { return std::sqrt(2.0) * boost::math::erf_inv(2.0 * u - 1.0); }
// Standard normal cdf.
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

void require(bool ok, const std::string& key, const std::string& expected, const std::string& got) {
  if (!ok) throw InputError({"", 0, key}, expected, got);
}

}  // namespace

const char* to_string(Kind k) { return distribution_kinds()[static_cast<std::size_t>(k)].data(); }

double Distribution::draw(double u1, double /*u2*/) const {
  switch (kind) {
    case Kind::kUniform: return a + (b - a) * u1;
    case Kind::kLogUniform: return std::exp(std::log(a) + (std::log(b) - std::log(a)) * u1);
    case Kind::kNormal: return a + b * probit(u1);
    case Kind::kTruncatedNormal: {
      const double alpha = (lo - a) / b, beta = (hi - a) / b;
      if (alpha < 0.0 && beta > 0.0) {
        // Inverse cdf on the truncated support: exact, one uniform, no rejection.
        const double fa = phi(alpha), fb = phi(beta);
        const double x = a + b * probit(fa + (fb - fa) * u1);
        return std::clamp(x, lo, hi);
      }
      // Wholly in one tail: mirrored into the lower tail, where the cdf and its inverse keep
      // their precision (erfc, erfc_inv; 1 - Phi(10) is not representable beside 1).
      const bool upper = alpha >= 0.0;
      const double l = upper ? -beta : alpha, h = upper ? -alpha : beta;  // l < h <= 0
      double z;
      if (h > -30.0) {
        const double fl = phi(l), fh = phi(h);
        const double u = fl + (fh - fl) * u1;
        z = -std::sqrt(2.0) * boost::math::erfc_inv(2.0 * u);
      } else {
        // Beyond 30 standard deviations the cdf underflows: the tail's own form,
        // P(|Z| > t | |Z| > |h|) = exp(-(t^2 - h^2) / 2) (Mills' ratio; relative error below
        // 1/h^2 = 0.1% there), inverted on [|h|, |l|].
        const double span = 1.0 - std::exp(-(l * l - h * h) / 2.0);
        z = -std::sqrt(h * h - 2.0 * std::log1p(-u1 * span));
      }
      const double x = a + b * (upper ? -z : z);
      return std::clamp(x, lo, hi);
    }
    case Kind::kChoice: {
      const auto j = std::min(values.size() - 1, static_cast<std::size_t>(u1 * static_cast<double>(values.size())));
      return values[j];
    }
  }
  return a;
}

void Distribution::validate(const std::string& key) const {
  const std::string got = format_number(a) + " and " + format_number(b);
  switch (kind) {
    case Kind::kUniform:
      require(std::isfinite(a) && std::isfinite(b) && a < b, key, "lo < hi", got);
      break;
    case Kind::kLogUniform:
      require(std::isfinite(a) && std::isfinite(b) && a > 0.0 && a < b, key, "0 < lo < hi", got);
      break;
    case Kind::kNormal:
      require(std::isfinite(a) && std::isfinite(b) && b > 0.0, key, "a finite mean and std > 0", got);
      break;
    case Kind::kTruncatedNormal:
      require(std::isfinite(a) && std::isfinite(b) && b > 0.0, key, "a finite mean and std > 0", got);
      require(lo < hi && std::isfinite(lo) && std::isfinite(hi), key, "truncation lo < hi",
              format_number(lo) + " to " + format_number(hi));
      break;
    case Kind::kChoice:
      require(!values.empty(), key, "a non-empty list of values", "none");
      for (double v : values) require(std::isfinite(v), key, "finite values", format_number(v));
      break;
  }
}

std::span<const std::string_view> distribution_kinds() {
  static constexpr std::string_view kKinds[] = {"uniform", "normal", "truncated_normal", "log_uniform", "choice"};
  return kKinds;
}

std::span<const Field<Distribution>> distribution_kind_fields() {
  static const Field<Distribution> list[] = {
      field<&Distribution::kind>({.key = "dist", .choices = distribution_kinds(), .meaning = "the distribution drawn from"}),
  };
  return list;
}

std::span<const Field<Distribution>> distribution_fields(Kind k) {
  using D = Distribution;
  static const Field<D> interval[] = {
      field<&D::a>({.key = "lo", .meaning = "the interval's lower end (`log_uniform`: > 0)"}),
      field<&D::b>({.key = "hi", .meaning = "its upper end (> lo)"}),
  };
  static const Field<D> normal[] = {
      field<&D::a>({.key = "mean", .meaning = "the mean"}),
      field<&D::b>({.key = "std", .lo = 0.0, .lo_open = true, .meaning = "the standard deviation"}),
  };
  static const Field<D> truncated[] = {
      field<&D::a>({.key = "mean", .meaning = "the mean"}),
      field<&D::b>({.key = "std", .lo = 0.0, .lo_open = true, .meaning = "the standard deviation"}),
      field<&D::lo>({.key = "lo", .meaning = "the support's lower end"}),
      field<&D::hi>({.key = "hi", .meaning = "its upper end (> lo)"}),
  };
  static const Field<D> choice[] = {
      field<&D::values>({.key = "values", .required = true, .note = "a non-empty array of numbers",
                         .meaning = "equally likely values"}),
  };
  switch (k) {
    case Kind::kUniform:
    case Kind::kLogUniform: return interval;
    case Kind::kNormal: return normal;
    case Kind::kTruncatedNormal: return truncated;
    case Kind::kChoice: return choice;
  }
  return interval;
}

Distribution distribution_defaults(Kind k) {
  Distribution d;
  d.kind = k;
  if (k == Kind::kTruncatedNormal) {  // mean 0, std 1 on [-1, 1]
    d.a = 0.0;
    d.b = 1.0;
    d.lo = -1.0;
    d.hi = 1.0;
  } else if (k == Kind::kNormal) {
    d.a = 0.0;
    d.b = 1.0;
  }
  return d;
}

std::span<const Field<Options>> montecarlo_fields() {
  static const Field<Options> list[] = {
      field<&Options::samples>({.key = "samples", .lo = 1, .hi = 100000000,
                                .meaning = "number of samples (`--samples` overrides)"}),
      field<&Options::seed>({.key = "seed", .lo = 0,
                             .meaning = "sample `i` draws from a Philox stream keyed by (seed, `i`) (`--seed` "
                                        "overrides)"}),
      field<&Options::worst>({.key = "worst", .lo = 0, .hi = 1000,
                              .meaning = "the worst samples written as studies, `worst/1.toml` .."}),
      field<&Options::chunk>({.key = "chunk", .lo = 1, .hi = 1000000,
                              .meaning = "samples simulated together (in parallel) before their rows are written"}),
      field<&Options::disturbance_bound>(
          {.key = "disturbance_bound", .lo = 0.0, .allow_infinite = true, .size = 2,
           .meaning = "the stated bounds the theorem's premises assume (`inf`: none)",
           .default_doc = "the study's own `sup\\|d1\\|`, `sup\\|d2\\|`"}),
      field<&Options::disturbance_rate>(
          {.key = "disturbance_rate", .lo = 0.0, .allow_infinite = true, .size = 2,
           .meaning = "likewise for the rates", .default_doc = "the study's own `sup\\|d1'\\|`, `sup\\|d2'\\|`"}),
      field<&Options::exceed_bounds>(
          {.key = "exceed_bounds",
           .meaning = "a sample beyond the stated bounds is bad input (exit 2) unless this is true; then such samples "
                      "are counted in `summary.json` and the report says so"}),
      field<&Options::verify>(
          {.key = "verify",
           .meaning = "verify the nominal study (as `chaintune verify`) for the report's verdict; false (or "
                      "`--no-verify`) skips it, and the report says so"}),
  };
  return list;
}

void Options::validate() const {
  check_fields(montecarlo_fields(), *this, "montecarlo");
  require(threads_in_range(threads), "--threads", kThreadsExpected, std::to_string(threads));
  require(ranks >= 1 && rank >= 0 && rank < ranks, "ranks", "0 <= rank < ranks",
          std::to_string(rank) + " of " + std::to_string(ranks));
  for (const Varied& v : vary) v.dist.validate("montecarlo.vary." + v.key);
}

std::vector<double> draws(const Options& o, long index) {
  using Rng = r123::Philox4x64;
  Rng rng;
  const Rng::key_type key = {{o.seed, kMonteCarloStream}};
  std::vector<double> out;
  out.reserve(o.vary.size());
  for (std::size_t j = 0; j < o.vary.size(); ++j) {
    const Rng::ctr_type ctr = {{static_cast<std::uint64_t>(index), j, 0, 0}};
    const auto r = rng(ctr, key);
    out.push_back(o.vary[j].dist.draw(r123::u01<double>(r[0]), r123::u01<double>(r[1])));
  }
  return out;
}

const char* SampleRecord::status() const { return sim::status_name(sim::run_status(settling.has_value(), diverged)); }

bool SampleRecord::outside_at_horizon() const {
  return !diverged && !settling &&
         (not_settled[0] == sim::NotSettled::kOutsideAtHorizon || not_settled[1] == sim::NotSettled::kOutsideAtHorizon);
}

bool SampleRecord::entered_too_late() const {
  return !diverged && !settling && !outside_at_horizon() &&
         (not_settled[0] == sim::NotSettled::kEnteredTooLate || not_settled[1] == sim::NotSettled::kEnteredTooLate);
}

SampleRecord make_record(long index, std::vector<double> drawn, const sim::Study& study,
                         const sim::RunSummary& run, const Options& o) {
  SampleRecord r;
  for (int i = 0; i < 2; ++i) {
    const model::Disturbance& d = i == 0 ? study.d1 : study.d2;
    if (d.sup_abs() > o.disturbance_bound[i] * (1 + 1e-12) || d.sup_rate() > o.disturbance_rate[i] * (1 + 1e-12))
      r.outside_bounds = true;
  }
  r.index = index;
  r.drawn = std::move(drawn);
  r.settling1 = run.sub[0].settling_time;
  r.settling2 = run.sub[1].settling_time;
  r.settling = run.overall_settling_time;
  r.not_settled = {run.sub[0].not_settled, run.sub[1].not_settled};
  r.diverged = run.diverged;
  r.residual_band = std::max(run.sub[0].residual_band, run.sub[1].residual_band);
  for (std::size_t i = 0; i < 2; ++i) {
    r.peak_torque[i] = run.sub[i].peak_torque;
    r.torque_variation_rate[i] = run.torque_variation_rate(i);
  }
  const std::vector<verify::LabelledRun> runs = {{"sample", study, run}};
  for (const verify::Check& c : verify::a_posteriori_checks(study, runs, /*residual_band=*/false)) {
    if (!c.subsystem) continue;
    const auto i = static_cast<std::size_t>(*c.subsystem - 1);
    const bool ok = c.status != verify::Status::kFail;
    if (c.id == "theorem5.a_b_aposteriori") r.a_b_aposteriori_holds[i] = ok;
    if (c.id == "theorem5.reaching_time") r.reaching_time_holds[i] = ok;
    if (c.id == "theorem5.reaching_rate") r.reaching_rate_holds[i] = ok;
  }
  return r;
}

long run(const Options& o, long first, long last, const MakeStudy& make, const ChunkSink& sink,
         const Callbacks& cb) {
  o.validate();
  if (last <= 0) last = o.samples;
  const int threads = o.threads > 0 ? o.threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  // Chunks are simulated a window at a time: the window's runs are one batch (lane groups of
  // one structure across its chunks, spread over the cores by work-stealing, so that no core
  // waits at a chunk's end), then its chunks are handed on one by one, in order. Which chunk a
  // sample is in, and its row, do not depend on the window.
  const long window = std::max(o.chunk, kWindowSamples / o.chunk * o.chunk);
  for (long from = first; from < last; from += window) {
    if (cb.stop && cb.stop()) return from;
    const long to = std::min(last, from + window);
    const auto n = static_cast<std::size_t>(to - from);
    // Pre-sized by index: each slot is written by one task; which thread does it never matters.
    std::vector<SampleRecord> records(n);
    std::vector<std::size_t> mine;  // the window's samples this process makes
    for (std::size_t j = 0; j < n; ++j) {
      const long index = from + static_cast<long>(j);
      if (o.ranks > 1 && index % o.ranks != o.rank) {
        records[j].index = -1;  // another process makes this one
      } else {
        mine.push_back(j);
      }
    }
    // The samples' studies (in parallel: each is a study file loaded and validated), then their
    // runs as one batch of sim::simulate_batch, then the records.
    // A sample the loader refuses: the first such in sample order is the error, whichever
    // thread met one first.
    std::vector<std::vector<double>> drawn(mine.size());
    std::vector<sim::Study> studies(mine.size());
    std::vector<std::exception_ptr> refused(mine.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, mine.size(), [&](std::size_t m) {
        const long index = from + static_cast<long>(mine[m]);
        try {
          drawn[m] = draws(o, index);
          studies[m] = make(index, drawn[m]);
        } catch (...) {
          refused[m] = std::current_exception();
        }
      });
    });
    for (const std::exception_ptr& e : refused)
      if (e) std::rethrow_exception(e);
    sim::BatchOptions batch;
    batch.threads = o.threads;
    if (cb.stop || cb.running)
      batch.progress = [&cb](double t) {
        if (cb.stop && cb.stop()) return false;
        if (cb.running) cb.running(t);
        return true;
      };
    std::atomic<long> ended{0};
    if (cb.finished)
      batch.finished = [&cb, &ended, from](std::size_t runs) {
        cb.finished(from + (ended += static_cast<long>(runs)));
      };
    const std::vector<sim::RunSummary> runs = sim::simulate_batch(studies, batch);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, mine.size(), [&](std::size_t m) {
        if (runs[m].stopped) return;
        const long index = from + static_cast<long>(mine[m]);
        records[mine[m]] = make_record(index, std::move(drawn[m]), studies[m], runs[m], o);
      });
    });
    // The window's chunks in order; a stop inside the runs leaves a chunk incomplete, and
    // nothing from it on is handed on. The stop is asked before each chunk (the window's first
    // asked it above), so an injected stop comes at the same chunk whatever the window.
    for (long begin = from; begin < to; begin += o.chunk) {
      if (begin != from && cb.stop && cb.stop()) return begin;
      const long end = std::min(to, begin + o.chunk);
      const auto b = static_cast<std::size_t>(begin - from), e = static_cast<std::size_t>(end - from);
      for (std::size_t m = 0; m < mine.size(); ++m)
        if (mine[m] >= b && mine[m] < e && runs[m].stopped) return begin;
      for (std::size_t j = b; j < e; ++j) {
        const SampleRecord& r = records[j];
        if (r.index >= 0 && r.outside_bounds && !o.exceed_bounds)
          throw InputError({"", 0, "montecarlo.disturbance_bound"},
                           "samples whose disturbances stay within the stated bounds (or exceed_bounds = true)",
                           "sample " + std::to_string(r.index) + " beyond them");
      }
      const std::vector<SampleRecord> chunk(std::make_move_iterator(records.begin() + static_cast<std::ptrdiff_t>(b)),
                                            std::make_move_iterator(records.begin() + static_cast<std::ptrdiff_t>(e)));
      sink(chunk);
      if (cb.progress) cb.progress(end, last);
    }
  }
  return last;
}

}  // namespace chaintune::montecarlo
