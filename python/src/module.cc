// _chaintune: the Python bindings of the workflow layer (pybind11, Debian's /usr/bin/python3).
// The package `chaintune` (python/chaintune/__init__.py) wraps this module; see docs/python.md.
//
// Every call releases the GIL while the library runs. Progress goes to a Python callable and
// Ctrl-C is noticed at the library's stop checks (a flag that a SIGINT handler sets, readable
// on every worker thread), so a run stops cleanly and KeyboardInterrupt is raised. Tables come back as
// columns: a 1-D NumPy array per column (float64, int64, or object holding str for text columns),
// each owning its buffer, so pandas.DataFrame(columns) takes them directly.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <signal.h>

#include <atomic>
#include <limits>
#include <optional>
#include <charconv>
#include <cstdlib>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/columns.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/workflow/workflow.h"

namespace py = pybind11;
using namespace chaintune;

namespace {

// A study as Python's Study value holds it: the name messages give it (its file, or "<toml>"),
// its text (read once), the folder relative paths in it resolve from, and the overrides (TOML
// values under key paths, as --set takes them). Each call loads it again from those, as the CLI
// loads its file, so a call's numbers are the CLI's.
workflow::CommonOptions common(const std::string& name, const std::string& text, const std::string& dir,
                               const std::vector<std::string>& overrides) {
  workflow::CommonOptions c;
  c.study = name;
  c.study_text = text;
  c.study_dir = dir;
  c.sets = overrides;
  return c;
}

// Ctrl-C during a call. Python runs its signal handlers on the main thread only, between
// bytecodes, so a run on worker threads (oneTBB) cannot ask Python whether a signal is pending.
// While a call made on the main thread runs, a SIGINT handler of ours records the signal in a
// flag every worker can read, then calls Python's own handler, which still raises
// KeyboardInterrupt (or runs the user's handler) once the call returns.
std::atomic<bool> g_sigint{false};
static_assert(std::atomic<bool>::is_always_lock_free, "read from a signal handler");
struct sigaction g_python_sigint {};

extern "C" void on_sigint(int signal, siginfo_t* info, void* context) {
  g_sigint.store(true);
  if ((g_python_sigint.sa_flags & SA_SIGINFO) != 0 && g_python_sigint.sa_sigaction != nullptr)
    g_python_sigint.sa_sigaction(signal, info, context);
  else if (g_python_sigint.sa_handler != SIG_IGN && g_python_sigint.sa_handler != SIG_DFL)
    g_python_sigint.sa_handler(signal);
}

// Installs on_sigint for the life of the object, on the main thread and when Python handles
// SIGINT (not when it ignores it or left the default); nested calls keep the outer one's.
class SigintRecorder {
 public:
  SigintRecorder() {
    if (PyThread_get_thread_ident() != main_thread_ident() || depth_++ > 0) return;
    struct sigaction now {};
    if (::sigaction(SIGINT, nullptr, &now) != 0) return;
    const bool python_handles = (now.sa_flags & SA_SIGINFO) != 0 || (now.sa_handler != SIG_IGN && now.sa_handler != SIG_DFL);
    if (!python_handles) return;
    g_python_sigint = now;
    g_sigint.store(false);
    struct sigaction ours {};
    ours.sa_sigaction = on_sigint;
    ours.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&ours.sa_mask);
    installed_ = ::sigaction(SIGINT, &ours, nullptr) == 0;
  }
  ~SigintRecorder() {
    if (PyThread_get_thread_ident() != main_thread_ident()) return;
    --depth_;
    if (installed_) ::sigaction(SIGINT, &g_python_sigint, nullptr);
  }
  SigintRecorder(const SigintRecorder&) = delete;
  SigintRecorder& operator=(const SigintRecorder&) = delete;
  static unsigned long& main_thread_ident() {
    static unsigned long id = 0;  // set when the module is imported (on the importing thread)
    return id;
  }

 private:
  static inline int depth_ = 0;  // main thread only
  bool installed_ = false;
};

// The hooks of one call: progress to `callback` (label, what, fraction), with the GIL taken
// back for the moment it needs it, and a stop when Ctrl-C was recorded (a flag: safe and cheap
// on any thread).
struct PyHooks {
  std::function<void(std::string, std::string, double)> callback;
  workflow::Hooks hooks;
  explicit PyHooks(std::function<void(std::string, std::string, double)> cb) : callback(std::move(cb)) {
    if (callback)
      hooks.progress = [this](const std::string& label, const std::string& what, double fraction) {
        if (what.empty()) return;
        py::gil_scoped_acquire gil;
        callback(label, what, fraction);
      };
    hooks.stop = [] { return g_sigint.load(); };
  }
};

// Runs `f` without the GIL; a stop raises KeyboardInterrupt (or what Python's handler raises).
template <typename F>
auto run(PyHooks& h, F&& f) {
  using R = decltype(f());
  std::optional<R> r;
  bool stopped = false;
  {
    SigintRecorder recorder;
    {
      py::gil_scoped_release nogil;
      try {
        r.emplace(f());
      } catch (const workflow::Interrupted&) {
        stopped = true;
      }
    }
    stopped = stopped || h.hooks.stopped();
  }
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Python's handler ran: its exception
  if (stopped) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return std::move(*r);
}

// A seed as the CLI and study files take it: below 2^63.
std::optional<std::uint64_t> checked_seed(std::optional<std::uint64_t> seed, const char* function) {
  if (seed && *seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw InputError({function, 0, "seed"}, "an integer in [0, 2^63 - 1]", std::to_string(*seed));
  return seed;
}

// A finished Monte Carlo run as Python keeps it (opaque): what MonteCarloResult.save writes from.
struct MonteCarloRun {
  std::shared_ptr<const workflow::MonteCarloResult> result;
  std::string study;
};

// A 1-D array that owns its buffer (no copy).
template <typename T>
py::array_t<T> owned(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule free_when_done(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {sizeof(T)}, heap->data(), free_when_done);
}

// A result's document (summary.json, verify.json, tune.json as the library builds them from its
// structs, before any text) as Python values: a missing number, which the document holds as
// NaN, is NaN; an absent text or table (null) is None.
py::object python_of(const nlohmann::json& j) {
  using V = nlohmann::json::value_t;
  switch (j.type()) {
    case V::boolean: return py::bool_(j.get<bool>());
    case V::number_integer: return py::int_(j.get<std::int64_t>());
    case V::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case V::number_float: return py::float_(j.get<double>());
    case V::string: return py::str(j.get_ref<const std::string&>());
    case V::array: {
      py::list out;
      for (const nlohmann::json& x : j) out.append(python_of(x));
      return out;
    }
    case V::object: {
      py::dict out;
      for (const auto& [key, x] : j.items()) out[py::str(key)] = python_of(x);
      return out;
    }
    case V::null:
    case V::binary:     // never in a result
    case V::discarded:  // never in a result
      break;
  }
  return py::none();
}

py::dict columns(io::Columns&& table) {
  py::dict out;
  for (io::Column& c : table) {
    if (auto* x = std::get_if<std::vector<double>>(&c.values)) {
      out[py::str(c.name)] = owned(std::move(*x));
    } else if (auto* n = std::get_if<std::vector<std::int64_t>>(&c.values)) {
      out[py::str(c.name)] = owned(std::move(*n));
    } else {
      // text: an array of Python str (dtype object), so that every column is an ndarray
      out[py::str(c.name)] = py::module_::import("numpy").attr("array")(
          py::cast(std::get<std::vector<std::string>>(c.values)), py::arg("dtype") = "object");
    }
  }
  return out;
}


}  // namespace

PYBIND11_MODULE(_chaintune, m) {
  m.doc() = "chaintune's workflows: load_study, simulate, verify, tune, montecarlo, sweep";
  m.attr("__version__") = CHAINTUNE_VERSION;  // the project's (CMakeLists.txt), as the CLI's --version
  // The exception type lives as long as the process: never destroyed, so nothing decrefs it after
  // the interpreter is finalised (what a function-local static py::exception would do at exit).
  // The module holds it as InputError; the translator reads it through this pointer.
  static const auto* const input_error_type = new py::exception<InputError>(m, "InputError", PyExc_ValueError);
  const py::exception<InputError>& input_error = *input_error_type;
  input_error.attr("__doc__") = py::str(
      "Bad input: a study, sweep or pipeline file, an override or an argument that chaintune refuses.\n\n"
      "A ValueError. str(e) is the command line's one-line message, FILE:LINE: key.path: expected ..., got ...;\n"
      "the attributes .file, .line and .key hold its parts.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      // The message is the CLI's one line; the key and file are attributes as well.
      py::object value = py::reinterpret_borrow<py::object>(input_error_type->ptr())(py::str(e.what()));
      value.attr("file") = e.where().file;
      value.attr("key") = e.where().key_path;
      value.attr("line") = e.where().line;
      PyErr_SetObject(input_error_type->ptr(), value.ptr());
    }
  });

  // numpy, and pybind11's numpy statics, now, while this thread holds the GIL: the first
  // py::array otherwise imports numpy inside a function-local static, which deadlocks two
  // threads that make their first call at once (one waits for the static, holding the GIL).
  py::module_::import("numpy");
  (void)py::array_t<double>(0);
  (void)py::array_t<std::int64_t>(0);
  (void)py::dtype::of<double>();
  SigintRecorder::main_thread_ident() = PyThread_get_thread_ident();

  m.def("_read", &io::read_study_text, py::arg("path"), "A study file's text (InputError when it cannot be read).");
  m.def(
      "_resolve",
      [](const std::string& name, const std::string& text, const std::string& dir, const std::vector<std::string>& overrides) {
        return io::resolved_study_toml(workflow::request_study(common(name, text, dir, overrides)));
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"));
  m.def(
      "_gains",
      [](const std::string& name, const std::string& text, const std::string& dir, const std::vector<std::string>& overrides) {
        std::vector<std::pair<std::string, double>> out;  // in the flat view's order
        for (const control::GainParameter& g :
             control::gain_parameters(workflow::request_study(common(name, text, dir, overrides)).study.gains))
          out.emplace_back(g.name, g.value);
        return out;
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"));

  m.def("gains_of", &io::gain_overrides_from, py::arg("path"),
        "The overrides that set another study's gains (every controller key), as --gains-from does.");

  using Callback = std::function<void(std::string, std::string, double)>;
  m.def(
      "_simulate",
      [](const std::string& name, const std::string& text, const std::string& dir,
         const std::vector<std::string>& overrides, Callback progress) {
        PyHooks h(std::move(progress));
        auto [summary, table] = run(h, [&] {
          std::vector<sim::TrajectoryRow> rows;
          const workflow::SimulateResult r = workflow::simulate(common(name, text, dir, overrides), h.hooks, &rows);
          return std::make_pair(io::summary_json(r.study, r.run, r.warnings), io::trajectory_columns(rows));
        });
        return py::make_tuple(python_of(summary), columns(std::move(table)));
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"), py::arg("progress") = nullptr);

  m.def(
      "_verify",
      [](const std::string& name, const std::string& text, const std::string& dir,
         const std::vector<std::string>& overrides, std::optional<int> threads, Callback progress) {
        PyHooks h(std::move(progress));
        workflow::VerifyOptions o;
        o.common = common(name, text, dir, overrides);
        o.threads = threads;
        auto [document, checks, deciding] = run(h, [&] {
          const verify::Verification v = workflow::verify(o, h.hooks);
          std::vector<std::size_t> failing;  // the checks that decide the verdict and fail, by row
          for (const verify::Check* c : v.report.deciding_failures())
            failing.push_back(static_cast<std::size_t>(c - v.report.checks.data()));
          return std::make_tuple(io::verify_json(v, name), io::checks_columns(v.report), failing);
        });
        return py::make_tuple(python_of(document), columns(std::move(checks)), deciding);
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"), py::arg("threads") = py::none(),
      py::arg("progress") = nullptr);

  m.def(
      "_tune",
      [](const std::string& name, const std::string& text, const std::string& dir,
         const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed, std::optional<int> threads,
         std::optional<double> max_time, Callback progress) {
        PyHooks h(std::move(progress));
        workflow::TuneOptions o;
        o.common = common(name, text, dir, overrides);
        o.seed = checked_seed(seed, "chaintune.tune");
        o.threads = threads;
        o.max_time = max_time;
        auto [json, history, tuned] = run(h, [&] {
          const workflow::TuneOutcome r = workflow::tune(o, h.hooks);
          return std::make_tuple(r.tune_json, io::history_columns(r.result), r.tuned_toml);
        });
        return py::make_tuple(python_of(json), columns(std::move(history)), tuned);
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"), py::arg("seed") = py::none(),
      py::arg("threads") = py::none(), py::arg("max_time") = py::none(), py::arg("progress") = nullptr);

  m.def(
      "_montecarlo",
      [](const std::string& name, const std::string& text, const std::string& dir,
         const std::vector<std::string>& overrides, std::optional<long> samples, std::optional<std::uint64_t> seed,
         std::optional<int> threads, std::optional<bool> verify, Callback progress) {
        PyHooks h(std::move(progress));
        workflow::MonteCarloOptions o;
        o.common = common(name, text, dir, overrides);
        o.samples = samples;
        o.seed = checked_seed(seed, "chaintune.montecarlo");
        o.threads = threads;
        o.verify = verify;
        auto [summary, table, worst, kept] = run(h, [&] {
          auto r = std::make_shared<workflow::MonteCarloResult>(workflow::montecarlo(o, h.hooks));
          if (!r->complete) throw workflow::Interrupted();
          return std::make_tuple(io::montecarlo_summary_json(r->summary), io::samples_columns(r->options, r->records),
                                 r->worst, r);
        });
        return py::make_tuple(python_of(summary), columns(std::move(table)), worst, MonteCarloRun{std::move(kept), name});
      },
      py::arg("name"), py::arg("text"), py::arg("dir"), py::arg("overrides"), py::arg("samples") = py::none(),
      py::arg("seed") = py::none(), py::arg("threads") = py::none(), py::arg("verify") = py::none(),
      py::arg("progress") = nullptr);

  py::class_<MonteCarloRun>(m, "_MonteCarloRun", "A finished Monte Carlo run, kept for MonteCarloResult.save.");
  m.def(
      "_save_montecarlo",
      [](const MonteCarloRun& run_, const std::string& out, bool force) {
        workflow::CommonOptions c;
        c.study = run_.study;
        c.out = out;
        c.out_given = true;
        c.force = force;
        c.quiet = true;
        PyHooks h(nullptr);
        run(h, [&] {
          workflow::save_montecarlo(*run_.result, c, h.hooks);
          return true;
        });
      },
      py::arg("run"), py::arg("out"), py::arg("force") = false);

  m.def(
      "_sweep",
      [](const std::string& path, const std::vector<std::string>& overrides, std::optional<int> threads,
         Callback progress) {
        PyHooks h(std::move(progress));
        workflow::SweepOptions o;
        o.common.study = path;
        o.common.sets = overrides;
        o.threads = threads;
        auto [summary, table] = run(h, [&] {
          const workflow::SweepOutcome r = workflow::sweep(o, h.hooks);
          return std::make_pair(io::sweep_json(r.file, r.runs, r.results, r.ranges),
                                io::sweep_columns(r.file, r.runs, r.results));
        });
        return py::make_tuple(python_of(summary), columns(std::move(table)));
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("threads") = py::none(),
      py::arg("progress") = nullptr);
}
