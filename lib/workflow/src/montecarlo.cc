// chaintune montecarlo as a library call: the samples of a study's [montecarlo] class, run in
// chunks (across the ranks of a Gatherer), kept in a checkpoint store until the last one, then
// samples.csv, summary.json, the report and worst/.

#include "checkpoint.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <future>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <mutex>
#include <sstream>

#include <oneapi/tbb/task_arena.h>

#include "chaintune/core/error.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/io/words.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/verify/verifier.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/sampled.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

namespace fs = std::filesystem;

// FNV-1a, 64 bits, of a file's bytes (none: the file cannot be read).
std::string file_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable";
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// What a resumed run must match: everything that determines a row. The resolved study (with
// the gains it runs, whatever their source), its [montecarlo] class (distributions, bounds,
// samples, seed, chunk; not the thread count, which changes no row), the bytes of every file
// the study reads (a CSV target), and the rows' header.
std::string fingerprint(const io::StudyFile& file, const montecarlo::Options& o) {
  io::StudyFile f = file;
  montecarlo::Options m = o;
  m.threads = 0;
  m.rank = 0;
  m.ranks = 1;
  m.verify = true;  // the samples do not depend on it: a resume may change it
  f.montecarlo = m;
  std::string s = io::resolved_study_toml(f);
  if (const auto* csv = std::get_if<model::CsvTarget>(&f.study.target.variant()))
    s += "# target.file " + csv->file + ": fnv1a64 " + file_digest(csv->file) + "\n";
  return s + io::samples_header(o);
}

// What the report says when [montecarlo] verify = false (or --no-verify).
constexpr const char* kVerifySkipped = "not run (montecarlo.verify = false or --no-verify)";

// Verdicts of nominal studies already verified in this process, by resolved study text (a
// pipeline's stages and a Python session verify the same study once).
std::mutex verdicts_lock;
std::map<std::string, std::string>& verdicts() {
  static std::map<std::string, std::string> known;
  return known;
}
std::optional<std::string> cached_verdict(const std::string& key) {
  const std::lock_guard hold(verdicts_lock);
  const auto it = verdicts().find(key);
  if (it == verdicts().end()) return std::nullopt;
  return it->second;
}
void remember_verdict(const std::string& key, const std::string& verdict) {
  const std::lock_guard hold(verdicts_lock);
  verdicts()[key] = verdict;
}

// The rows of a checkpoint, each proven in place: the header exactly, then sample 0, 1, ... in
// order, no more than the run has. A checkpoint that fails is refused, naming the row.
std::vector<montecarlo::SampleRecord> checked_rows(const std::string& text, const montecarlo::Options& options,
                                                   const std::string& name) {
  const std::string header = io::samples_header(options);
  if (text.compare(0, header.size(), header) != 0)
    throw InputError({name, 1, "--resume"}, "the checkpoint's header, exactly as the run writes it",
                     text.empty() ? "an empty file" : "a different first line");
  std::vector<montecarlo::SampleRecord> rows = io::parse_samples(text, options, name);
  if (static_cast<long>(rows.size()) > options.samples)
    throw InputError({name, 0, "--resume"}, "at most " + std::to_string(options.samples) + " rows (the run's samples)",
                     std::to_string(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].index != static_cast<long>(i))
      throw InputError({name, static_cast<int>(i) + 2, "--resume"},
                       "sample " + std::to_string(i) + " in row " + std::to_string(i + 1) +
                           " (the rows in sample order, none missing or repeated)",
                       "sample " + std::to_string(rows[i].index));
    // The drawn values are the sample's own (its stream, keyed by seed and index).
    if (rows[i].drawn != montecarlo::draws(options, static_cast<long>(i)))
      throw InputError({name, static_cast<int>(i) + 2, "--resume"},
                       "the values sample " + std::to_string(i) + " draws", "other values in its row");
  }
  return rows;
}

// The run's options: the study's [montecarlo] with the request's overrides, validated.
montecarlo::Options resolved_options(const MonteCarloOptions& o, const io::StudyTemplate& base) {
  montecarlo::Options options = *base.nominal().montecarlo;
  if (o.samples) options.samples = *o.samples;
  if (o.threads) options.threads = *o.threads;
  if (o.seed) options.seed = *o.seed;
  if (o.verify) options.verify = *o.verify;
  try {
    options.validate();
  } catch (const InputError& e) {
    throw e.located(o.common.study);
  }
  return options;
}

// The nominal study's verification in one line: the verdict, the checks that decide it.
std::string verdict_text(const verify::Verification& v) {
  return io::verdict_line(v.report) + "; " + std::to_string(v.runs.size()) + " runs, see chaintune verify for the report";
}

// The ranks' rows of a chunk, merged back into sample order (each row starts with its index).
std::string in_sample_order(const std::vector<std::string>& parts) {
  std::vector<std::pair<long, std::string>> lines;
  for (const std::string& part : parts) {
    std::stringstream ss(part);
    for (std::string l; std::getline(ss, l);) lines.emplace_back(std::stol(l.substr(0, l.find(','))), l + "\n");
  }
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (const auto& [index, l] : lines) text += l;
  return text;
}

// The worst samples as studies that replay their rows (worst/N.toml), worst first.
template <class Make>
std::vector<io::StudyFile> worst_studies(const std::vector<montecarlo::SampleRecord>& records,
                                         const montecarlo::Options& options, const Make& make) {
  std::vector<io::StudyFile> out;
  for (std::size_t idx : montecarlo::worst_samples(records, static_cast<std::size_t>(options.worst))) {
    io::StudyFile sample = make(records[idx].index, records[idx].drawn);
    sample.montecarlo.reset();
    sample.study.simulation.engine = sim::batch_engine(sample.study);  // replays its row exactly
    out.push_back(std::move(sample));
  }
  return out;
}

// A complete run's folder: samples.csv, the worst samples as studies, the figures, the report,
// summary.json (last: the marker); then the line for the terminal.
void write_outputs(const MonteCarloOptions& o, const Hooks& hooks, const std::string& text,
                   const std::vector<montecarlo::SampleRecord>& records, const montecarlo::Options& options,
                   const std::vector<io::StudyFile>& worst_files, const montecarlo::Summary& summary) {
  io::OutputSet out(o.common.out);
  {
    io::BufferedFile f(out.staging_path("samples.csv"));
    f.buffer() = text;
    f.close();
    out.add("samples.csv");
  }
  for (std::size_t k = 0; k < worst_files.size(); ++k)
    out.write("worst/" + std::to_string(k + 1) + ".toml", io::resolved_study_toml(worst_files[k]));
  write_montecarlo_report(out, summary, options, records, worst_files.empty() ? nullptr : &worst_files.front(),
                          *summary.nominal_verdict, hooks.figures);
  out.write("summary.json", io::montecarlo_summary_text(summary));  // last: the marker
  std::vector<std::string> replaces = {"worst", "report.html", "worst_trajectory.csv"};
  replaces.insert(replaces.end(), kMonteCarloFigureFiles.begin(), kMonteCarloFigureFiles.end());
  out.commit(replaces);
  if (!o.common.quiet)
    hooks.note("wrote " + escape_control(out.path()) + "/{samples.csv,summary.json,report.md,report.html,worst/,figures}");
  const montecarlo::SettlingQuantiles& st = summary.overall;
  // A quantile that falls on an unsettled sample is "not settled", never a number.
  char line_text[400];
  std::snprintf(line_text, sizeof line_text, "%ld samples: overall settling p50 %s, p90 %s, max %s; not settled %ld, diverged %ld\n",
                options.samples, io::settling_words(st.at[0].value).c_str(), io::settling_words(st.at[1].value).c_str(),
                io::settling_words(st.max).c_str(), summary.failure.at("not_settled").k, summary.failure.at("diverged").k);
  hooks.result(line_text);
}

}  // namespace

MonteCarloResult montecarlo(const MonteCarloOptions& o, const Hooks& hooks, const Gatherer& world) {
  const io::StudyTemplate base = request_template(o.common);
  if (!base.nominal().montecarlo)
    throw InputError({o.common.study, 0, "montecarlo"}, "a [montecarlo] section (see docs/study-file.md)", "none");
  // The samples' a posteriori columns are Theorem 5's conditions on its filter.
  if (base.nominal().study.law != control::Law::kTheorem5)
    throw InputError({o.common.study, 0, "controller.law"},
                     "\"theorem5\" (montecarlo checks Theorem 5's conditions on every sample)", "\"ism\"");
  montecarlo::Options options = resolved_options(o, base);
  const auto make = [&](long index, const std::vector<double>& drawn) {
    return sample_study(base, options, index, drawn, kMonteCarloVary);
  };
  // Every sample's study must load: check the first one before anything is written.
  (void)make(0, montecarlo::draws(options, 0));
  options.rank = world.rank();
  options.ranks = world.size();
  const bool root = world.rank() == 0;
  const bool in_memory = o.common.out.empty();
  if (in_memory && o.resume)
    throw InputError({"<none>", 0, "--resume"}, "an output folder holding an interrupted run", "no output folder");

  const fs::path dir(o.common.out);
  std::unique_ptr<CheckpointStore> store;
  if (in_memory)
    store = std::make_unique<MemoryCheckpoint>();
  else
    store = std::make_unique<FolderCheckpoint>(dir);
  std::optional<io::FolderLock> lock;  // one run at a time on a folder (a second is refused)
  if (root && !in_memory) lock.emplace(o.common.out);
  const std::string print = fingerprint(base.nominal(), options);
  const std::string rows_name = in_memory ? std::string("<memory>") : (dir / ".montecarlo.partial" / "samples.csv").string();
  long first = 0;
  std::vector<fs::path> created;  // the folders a new run creates, deepest first
  if (!root) {
    // Rank 0 prepared the folder (or found the resume point); the others only make samples.
  } else if (o.resume) {
    const auto found = store->fingerprint();
    if (!found)
      throw InputError({o.common.out, 0, "--resume"}, "a folder with an interrupted montecarlo run", "none there");
    if (*found != print)
      throw InputError({o.common.out, 0, "--resume"}, "the interrupted run's study, class, samples, seed, chunk and input files",
                       "a different one");
    // Keep the whole rows; a row cut by the kill is dropped and made again. Every kept row is
    // checked in place before the run continues from them.
    first = static_cast<long>(checked_rows(store->rows(), options, rows_name).size());
  } else {
    if (!in_memory) {
      io::OutputSet::check(o.common.out, o.common.force, input_files(o.common, base.nominal().study));
      for (fs::path p = fs::absolute(dir); !p.empty() && !fs::exists(p); p = p.parent_path()) created.push_back(p);
    }
    store->start(print, io::samples_header(options));
  }

  first = world.broadcast(first);

  Progress line(hooks, "montecarlo", o.common.quiet || !root);
  montecarlo::Callbacks cb;
  // A stop must be the same on every rank; across processes Ctrl-C goes to mpirun instead.
  // Sticky once seen; the verification beside the samples reads what these checks saw, without
  // checks of its own (an injected stop, CHAINTUNE_TEST_SIGNAL, then counts the samples' only).
  std::atomic<bool> stop_seen{false};
  if (world.size() == 1)
    cb.stop = [&hooks, &stop_seen] {
      if (!stop_seen && hooks.stopped()) stop_seen = true;
      return stop_seen.load();
    };
  // The line advances as each lane group ends, and a long group shows how far its runs are (from
  // the worker threads: one at a time, and a thread that finds the line busy skips its update).
  std::atomic<long> samples_done{first};
  std::mutex running_line;
  const auto show = [&line, &samples_done, &options](const std::string& what) {
    line.update(what, static_cast<double>(samples_done.load()) / static_cast<double>(options.samples));
  };
  const auto raise_done = [&samples_done](long done) {  // a maximum that no thread's update undoes
    long seen = samples_done.load();
    while (done > seen && !samples_done.compare_exchange_weak(seen, done)) {
    }
  };
  cb.progress = [&](long done, long total) {
    const std::lock_guard lock(running_line);
    raise_done(done);
    show(std::to_string(samples_done.load()) + " of " + std::to_string(total) + " samples");
  };
  cb.finished = [&](long done) {
    if (stop_seen) return;  // a group the stop ended early (and no stop check: they are counted)
    const std::unique_lock lock(running_line, std::try_to_lock);
    raise_done(done);
    if (!lock.owns_lock()) return;
    show(std::to_string(samples_done.load()) + " of " + std::to_string(options.samples) + " samples");
  };
  const double horizon = base.nominal().study.simulation.horizon;
  cb.running = [&](double t) {
    const std::unique_lock lock(running_line, std::try_to_lock);
    if (!lock.owns_lock()) return;
    char what[160];
    std::snprintf(what, sizeof what, "%ld of %ld samples (a run at t = %.0f of %g s)", samples_done.load(),
                  options.samples, t, horizon);
    show(what);
  };
  // The nominal study's verification verdict (chaintune verify with the study's [verify]), made
  // once per nominal study in this process (the verdict depends on nothing else); or skipped.
  // It runs on a thread of its own beside the samples (its runs are few and partly serial, so
  // there it fills the cores' idle moments instead of adding its time after the samples), and
  // if the samples end first its progress is shown until it is made. With --threads 1 it
  // follows the samples instead, so that the command keeps to the one core asked for; its own
  // parallel parts use at most the threads asked for.
  struct VerifyProgress {
    std::mutex lock;
    std::string stage;
    double fraction = 0.0;
  } verify_progress;
  std::atomic<bool> abandoned{false};  // the run ends without its verdict: stop the verification
  const auto stopped = [&] { return abandoned || stop_seen; };
  const auto nominal_verdict = [&]() -> std::string {
    if (!options.verify) return std::string(kVerifySkipped);
    const std::string key = io::resolved_study_toml(base.nominal());
    if (const auto known = cached_verdict(key)) return *known;
    const verify::Progress progress = [&verify_progress](const std::string& stage, int done, int total) {
      const std::lock_guard hold(verify_progress.lock);
      verify_progress.stage = "nominal study: " + stage + " " + std::to_string(done) + "/" + std::to_string(total);
      verify_progress.fraction = static_cast<double>(done) / total;
    };
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    const verify::Verification v =
        arena.execute([&] { return verify::verify(base.nominal().study, base.nominal().verify, progress, stopped); });
    if (stopped()) throw Interrupted();  // cut short: no verdict (the samples are in the checkpoint)
    const std::string verdict = verdict_text(v);
    remember_verdict(key, verdict);
    return verdict;
  };
  std::future<std::string> verdict_made;
  if (root && options.threads != 1) verdict_made = std::async(std::launch::async, nominal_verdict);
  // Leaving without the verdict (interrupted, a refused sample): the verification stops, and
  // the future's destructor waits only for that.
  struct Abandon {
    std::atomic<bool>& flag;
    ~Abandon() { flag = true; }
  } const abandon_on_exit{abandoned};
  const auto verdict_of_nominal = [&] {
    if (!verdict_made.valid()) verdict_made = std::async(std::launch::async, nominal_verdict);  // --threads 1
    if (verdict_made.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      Progress verifying(hooks, "verify", o.common.quiet);
      while (verdict_made.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
        if (cb.stop) (void)cb.stop();  // a Ctrl-C now reaches the verification
        const std::lock_guard hold(verify_progress.lock);
        verifying.update(verify_progress.stage, verify_progress.fraction);
      }
    }
    return verdict_made.get();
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
          store->append(in_sample_order(world.gather(mine)));
        },
        cb);
  } catch (const InputError& e) {
    // Bad input found by a later sample (a draw the loader or the stated bounds refuse): leave
    // nothing of this new run behind, as for any bad input, and name the study file. Any rank
    // may find it (rank 0 then waits for this rank's rows): the checkpoint was started before
    // the samples ran, and the folders go while empty (rank 0 created them).
    if (!o.resume && !in_memory) {
      store->discard();
      std::error_code ec;
      if (root) {
        for (const fs::path& p : created) fs::remove(p, ec);
      } else {
        fs::remove(dir, ec);
      }
    }
    throw SampleRefused(e.located(o.common.study));
  }
  store->close();
  MonteCarloResult result;
  result.options = options;
  result.inputs = input_files(o.common, base.nominal().study);
  for (std::string& p : result.inputs)  // as they are now: a later save may be made from elsewhere
    if (!p.empty()) p = fs::absolute(p).string();
  if (!root) return result;  // rank 0 writes every output
  line.done();
  const std::string text = store->rows();
  result.records = io::parse_samples(text, options, rows_name);
  if (reached < options.samples) {
    if (o.resumable && !in_memory)
      hooks.note("chaintune: interrupted after " + std::to_string(reached) + " of " + std::to_string(options.samples) +
                 " samples; continue with --resume");
    if (in_memory) store->discard();
    return result;
  }
  result.complete = true;
  montecarlo::Summary summary = montecarlo::summarize(result.records, options, o.common.study);
  const std::vector<io::StudyFile> worst = worst_studies(result.records, options, make);
  for (const io::StudyFile& w : worst) result.worst.push_back(io::resolved_study_toml(w));
  if (in_memory) {
    store->discard();
    summary.nominal_verdict = verdict_of_nominal();
    result.summary = std::move(summary);
    return result;
  }
  summary.nominal_verdict = verdict_of_nominal();
  write_outputs(o, hooks, text, result.records, options, worst, summary);
  store->discard();
  result.summary = std::move(summary);
  return result;
}

void save_montecarlo(const MonteCarloResult& r, const CommonOptions& common, const Hooks& hooks) {
  if (!r.complete || !r.summary.nominal_verdict)
    throw InputError({common.out, 0, "out"}, "a complete Monte Carlo run to save", "a run that stopped");
  const io::FolderLock lock(common.out);
  io::OutputSet::check(common.out, common.force, r.inputs);
  std::string text = io::samples_header(r.options);
  for (const montecarlo::SampleRecord& record : r.records)
    if (record.index >= 0) io::append_sample_row(text, record);
  std::vector<io::StudyFile> worst;
  for (std::size_t k = 0; k < r.worst.size(); ++k)
    worst.push_back(io::parse_study_file(r.worst[k], common.study + ": worst/" + std::to_string(k + 1) + ".toml"));
  MonteCarloOptions o;
  o.common = common;
  write_outputs(o, hooks, text, r.records, r.options, worst, r.summary);
}

}  // namespace chaintune::workflow
