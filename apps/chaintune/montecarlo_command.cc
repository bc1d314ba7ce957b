#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "commands.h"
#include "interrupt.h"
#include "mpi_world.h"
#include "progress.h"
#include "report_page.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::app {

namespace {

namespace fs = std::filesystem;

// Where a run keeps its rows until it completes; --resume continues from it.
constexpr const char* kPartial = ".montecarlo.partial";

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What a resumed run must match: the resolved study and the engine's options.
std::string fingerprint(const io::StudyFile& file, const montecarlo::Options& o) {
  io::StudyFile f = file;
  f.montecarlo.reset();
  std::string s = io::resolved_study_toml(f);
  s += "# montecarlo: samples " + std::to_string(o.samples) + ", seed " + std::to_string(o.seed) + ", chunk " +
       std::to_string(o.chunk) + "\n" + io::samples_header(o);
  return s;
}

}  // namespace

namespace {
int montecarlo_on(const MpiWorld& world, const MonteCarloOptions& o) {
  const io::StudyTemplate base = io::StudyTemplate::load(o.common.study, overrides(o.common));
  if (!base.nominal().montecarlo)
    throw InputError({o.common.study, 0, "montecarlo"}, "a [montecarlo] section (see docs/study-file.md)", "none");
  // The samples' a posteriori columns are Theorem 5's conditions on its filter.
  if (base.nominal().study.law != control::Law::kTheorem5)
    throw InputError({o.common.study, 0, "controller.law"},
                     "\"theorem5\" (montecarlo checks Theorem 5's conditions on every sample)", "\"ism\"");
  montecarlo::Options options = *base.nominal().montecarlo;
  if (o.samples) options.samples = *o.samples;
  if (o.threads) options.threads = *o.threads;
  if (o.seed) options.seed = *o.seed;
  try {
    options.validate();
  } catch (const InputError& e) {
    throw InputError(o.common.study + ": " + e.what());
  }
  std::vector<std::string> keys;
  for (const auto& v : options.vary) keys.push_back(v.key);
  const auto make = [&](long index, const std::vector<double>& drawn) {
    try {
      return base.with(keys, drawn);
    } catch (const InputError& e) {
      throw InputError(o.common.study + ": montecarlo.vary: sample " + std::to_string(index) +
                       " makes a study the loader refuses: " + e.what());
    }
  };
  // Every sample's study must load: check the first one before anything is written.
  (void)make(0, montecarlo::draws(options, 0));
  options.rank = world.rank();
  options.ranks = world.size();
  const bool root = world.rank() == 0;

  const fs::path dir(o.common.out), partial = dir / kPartial;
  const std::string print = fingerprint(base.nominal(), options);
  long first = 0;
  bool created_dir = false;
  if (!root) {
    // Rank 0 prepared the folder (or found the resume point); the others only make samples.
  } else if (o.resume) {
    if (!fs::exists(partial / "fingerprint"))
      throw InputError({o.common.out, 0, "--resume"}, "a folder with an interrupted montecarlo run", "none there");
    if (read_all(partial / "fingerprint") != print)
      throw InputError({o.common.out, 0, "--resume"}, "the same study, samples, seed and chunk as the interrupted run",
                       "a different one");
    // Keep the whole rows; a row cut by the kill is dropped and made again.
    std::string rows = read_all(partial / "samples.csv");
    rows.resize(rows.rfind('\n') + 1);
    {
      std::ofstream(partial / "samples.csv", std::ios::binary | std::ios::trunc) << rows;
    }
    first = static_cast<long>(io::parse_samples(rows, options, (partial / "samples.csv").string()).size());
  } else {
    io::OutputSet::check(o.common.out, o.common.force);
    created_dir = !fs::exists(dir);
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    std::ofstream(partial / "fingerprint", std::ios::binary) << print;
    std::ofstream(partial / "samples.csv", std::ios::binary) << io::samples_header(options);
  }

  first = world.broadcast(first);

  ProgressLine line("montecarlo", o.common.quiet || !root);
  const InterruptGuard guard;  // Ctrl-C: stop after the current chunk, keep the rows for --resume
  std::FILE* rows = nullptr;
  if (root) {
    rows = std::fopen((partial / "samples.csv").c_str(), "ab");
    if (rows == nullptr) throw std::runtime_error((partial / "samples.csv").string() + ": cannot append");
  }
  montecarlo::Callbacks cb;
  // A stop must be the same on every rank; across processes Ctrl-C goes to mpirun instead.
  if (world.size() == 1) cb.stop = [] { return InterruptGuard::interrupted(); };
  cb.progress = [&line](long done, long total) {
    line.update(std::to_string(done) + " of " + std::to_string(total) + " samples",
                static_cast<double>(done) / static_cast<double>(total));
  };
  long reached = 0;
  try {
    reached = montecarlo::run(
        options, first, 0, [&](long i, const std::vector<double>& d) { return make(i, d).study; },
        [&](const std::vector<montecarlo::SampleRecord>& chunk) {
          std::string mine;
          for (const auto& r : chunk)
            if (r.index >= 0) io::append_sample_row(mine, r);
          if (!root) {
            (void)world.gather(mine);
            return;
          }
          // The ranks' rows, merged back into sample order (each row starts with its index).
          std::vector<std::pair<long, std::string>> lines;
          for (const std::string& part : world.gather(mine)) {
            std::stringstream ss(part);
            for (std::string l; std::getline(ss, l);) lines.emplace_back(std::stol(l.substr(0, l.find(','))), l + "\n");
          }
          std::sort(lines.begin(), lines.end());
          std::string text;
          for (const auto& [index, l] : lines) text += l;
          // In sample order, whole chunks: a kill leaves complete rows and at most one cut row.
          if (std::fwrite(text.data(), 1, text.size(), rows) != text.size() || std::fflush(rows) != 0)
            throw std::runtime_error((partial / "samples.csv").string() + ": write failed");
        },
        cb);
  } catch (const InputError& e) {
    // Bad input found by a later sample (a draw the loader or the stated bounds refuse): leave
    // nothing behind, as for any bad input, and name the study file.
    if (rows != nullptr) {
      std::fclose(rows);
      std::error_code ec;
      if (!o.resume) {
        fs::remove_all(partial, ec);
        if (created_dir) fs::remove(dir, ec);
      }
    }
    throw e.located(o.common.study);
  } catch (...) {
    if (rows != nullptr) std::fclose(rows);
    throw;
  }
  if (!root) return 0;  // rank 0 writes every output
  std::fclose(rows);
  line.done();
  if (reached < options.samples) {
    if (o.resumable)
      std::fprintf(stderr, "chaintune: interrupted after %ld of %ld samples; continue with --resume\n", reached,
                   options.samples);
    return kExitInterrupted;
  }

  const std::string text = read_all(partial / "samples.csv");
  const auto records = io::parse_samples(text, options, (partial / "samples.csv").string());
  nlohmann::json summary = io::montecarlo_summary_json(records, options, o.common.study);
  io::OutputSet out(o.common.out);
  {
    io::BufferedFile f(out.staging_path("samples.csv"));
    f.buffer() = text;
    f.close();
    out.add("samples.csv");
  }
  int k = 1;
  std::optional<io::StudyFile> worst;
  for (std::size_t idx : io::worst_samples(records, static_cast<std::size_t>(options.worst))) {
    io::StudyFile sample = make(records[idx].index, records[idx].drawn);
    sample.montecarlo.reset();
    sample.study.simulation.engine = sim::batch_engine(sample.study);  // replays its row exactly
    out.write("worst/" + std::to_string(k++) + ".toml", io::resolved_study_toml(sample));
    if (!worst) worst = sample;
  }
  // The nominal study's verification verdict (chaintune verify with the study's [verify]).
  std::string verdict;
  {
    const verify::Verification v = verify::verify(base.nominal().study, base.nominal().verify);
    verdict = v.report.passed() ? "pass" : "fail";
    const auto failing = v.report.deciding_failures();
    if (!failing.empty()) {
      verdict += " (failing:";
      for (const verify::Check* c : failing)
        verdict += " " + c->id + (c->subsystem ? " [sub " + std::to_string(*c->subsystem) + "]" : "");
      verdict += ")";
    }
    verdict += "; " + std::to_string(v.runs.size()) + " runs, see chaintune verify for the report";
  }
  summary["nominal_verdict"] = verdict;
  write_montecarlo_report(out, summary, options, records, worst ? &*worst : nullptr, verdict);
  out.write("summary.json", summary.dump(2) + "\n");  // last: the marker
  out.commit({"worst", "report.html", "settling_hist.png", "settling_ecdf.png", "settling_vs_parameters.png",
              "worst_run.png", "worst_path.png", "worst_trajectory.csv"});
  std::error_code ec;
  fs::remove_all(partial, ec);
  if (!o.common.quiet)
    std::fprintf(stderr, "wrote %s/{samples.csv,summary.json,report.md,report.html,worst/,figures}\n",
                 escape_control(out.path()).c_str());
  const auto& st = summary["settling_time"]["overall"];
  // A quantile that falls on an unsettled sample is "not settled", never a number.
  std::printf("%ld samples: overall settling p50 %s, p90 %s, max %s; not settled %ld, diverged %ld\n",
              options.samples, settling_text(st["p50"]["value"], 3).c_str(), settling_text(st["p90"]["value"], 3).c_str(),
              settling_text(st["max"], 3).c_str(), summary["failure"]["not_settled"]["count"].get<long>(),
              summary["failure"]["diverged"]["count"].get<long>());
  return 0;
}

}  // namespace

int run_montecarlo(const MonteCarloOptions& o) {
  const MpiWorld world;
  if (world.size() == 1) return montecarlo_on(world, o);
  // Across processes a failure on one rank must end them all.
  try {
    return montecarlo_on(world, o);
  } catch (const InputError& e) {
    if (world.rank() == 0) std::fprintf(stderr, "chaintune: %s\n", e.what());
    world.abort(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chaintune: error (rank %d): %s\n", world.rank(), e.what());
    world.abort(1);
  }
}

}  // namespace chaintune::app
