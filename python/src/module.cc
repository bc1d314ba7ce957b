// _chaintune: the Python bindings of the workflow layer (pybind11, Debian's /usr/bin/python3).
// The package `chaintune` (python/chaintune/__init__.py) wraps this module; see docs/python.md.
//
// Every call releases the GIL while the library runs. Progress goes to a Python callable and
// Ctrl-C is noticed at the library's progress checks (the stop hook asks Python for pending
// signals), so a run stops cleanly and KeyboardInterrupt is raised. Tables come back as
// columns: a 1-D NumPy array per column (float64, int64, or a list of str for text columns),
// each owning its buffer, so pandas.DataFrame(columns) takes them directly.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <charconv>
#include <cstdlib>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/workflow/workflow.h"

namespace py = pybind11;
using namespace chaintune;

namespace {

// A study as a request needs it: the file and the overrides (the loader reads the file again
// for each call, as the CLI does, so a call's numbers are the CLI's).
struct Study {
  std::string path;
  std::vector<std::string> overrides;
  std::string resolved;  // the study as the loader resolved it (TOML)
};

workflow::CommonOptions common(const Study& s) {
  workflow::CommonOptions c;
  c.study = s.path;
  c.sets = s.overrides;
  return c;
}

// The hooks of one call: progress to `callback` (label, what, fraction), and a stop when Python
// has a pending signal (Ctrl-C), both with the GIL taken back for the moment they need it.
struct PyHooks {
  std::function<void(std::string, std::string, double)> callback;
  std::atomic<bool> interrupted{false};
  workflow::Hooks hooks;
  explicit PyHooks(std::function<void(std::string, std::string, double)> cb) : callback(std::move(cb)) {
    if (callback)
      hooks.progress = [this](const std::string& label, const std::string& what, double fraction) {
        if (what.empty()) return;
        py::gil_scoped_acquire gil;
        callback(label, what, fraction);
      };
    hooks.stop = [this] {
      if (interrupted) return true;
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        interrupted = true;
      }
      return interrupted.load();
    };
  }
};

// Runs `f` without the GIL; a stop raises KeyboardInterrupt.
template <typename F>
auto run(PyHooks& h, F&& f) {
  using R = decltype(f());
  std::optional<R> r;
  bool stopped = false;
  {
    py::gil_scoped_release nogil;
    try {
      r.emplace(f());
    } catch (const workflow::Interrupted&) {
      stopped = true;
    }
  }
  if (stopped || h.interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return std::move(*r);
}

// A 1-D array that owns its buffer (no copy).
template <typename T>
py::array_t<T> owned(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule free_when_done(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {sizeof(T)}, heap->data(), free_when_done);
}

bool parses_as_double(const std::string& c, double& x) {
  if (c.empty()) {
    x = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  x = std::strtod(c.c_str(), &end);
  return end == c.c_str() + c.size();
}
bool is_integer(const std::string& c) {
  if (c.empty()) return false;
  std::size_t i = c[0] == '-' ? 1 : 0;
  return i < c.size() && c.find_first_not_of("0123456789", i) == std::string::npos && c.size() < 19;
}

// A CSV table (the exact text the CLI writes) as columns: int64 where every cell is an integer,
// float64 where every cell is a number or empty (NaN: "not settled"), text otherwise.
py::dict columns(const std::string& csv) {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> cells;
  std::stringstream in(csv);
  std::string line;
  std::getline(in, line);
  {
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) names.push_back(c);
  }
  cells.resize(names.size());
  while (std::getline(in, line)) {
    // RFC 4180 cells: a quoted one may hold commas, and "" is a quote.
    std::size_t j = 0;
    std::string cell;
    bool quoted = false;
    for (std::size_t k = 0; k <= line.size(); ++k) {
      const char ch = k < line.size() ? line[k] : ',';
      if (quoted) {
        if (ch == '"' && k + 1 < line.size() && line[k + 1] == '"') {
          cell += '"';
          ++k;
        } else if (ch == '"') {
          quoted = false;
        } else {
          cell += ch;
        }
      } else if (ch == '"') {
        quoted = true;
      } else if (ch == ',') {
        if (j < cells.size()) cells[j].push_back(cell);
        ++j;
        cell.clear();
      } else {
        cell += ch;
      }
    }
  }
  py::dict out;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto& col = cells[j];
    bool ints = true, numbers = true;
    std::vector<double> xs(col.size());
    for (std::size_t i = 0; i < col.size(); ++i) {
      ints = ints && is_integer(col[i]);
      numbers = numbers && parses_as_double(col[i], xs[i]);
    }
    if (ints && !col.empty()) {
      std::vector<std::int64_t> v(col.size());
      for (std::size_t i = 0; i < col.size(); ++i) v[i] = std::stoll(col[i]);
      out[py::str(names[j])] = owned(std::move(v));
    } else if (numbers) {
      out[py::str(names[j])] = owned(std::move(xs));
    } else {
      out[py::str(names[j])] = py::cast(col);
    }
  }
  return out;
}

std::string dump(const nlohmann::json& j) { return j.dump(2) + "\n"; }

}  // namespace

PYBIND11_MODULE(_chaintune, m) {
  m.doc() = "chaintune's workflows: load_study, simulate, verify, tune, montecarlo, sweep";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      // The message is the CLI's one line; the key and file are attributes as well.
      py::object value = py::reinterpret_borrow<py::object>(input_error.ptr())(py::str(e.what()));
      value.attr("file") = e.where().file;
      value.attr("key") = e.where().key_path;
      value.attr("line") = e.where().line;
      PyErr_SetObject(input_error.ptr(), value.ptr());
    }
  });

  py::class_<Study>(m, "Study")
      .def_readonly("path", &Study::path)
      .def_readonly("overrides", &Study::overrides)
      .def_readonly("resolved_toml", &Study::resolved)
      .def("__repr__", [](const Study& s) { return "<chaintune.Study " + s.path + ">"; });

  m.def(
      "load_study",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        const io::StudyFile f = io::load_study_file(path, overrides);
        return Study{path, overrides, io::resolved_study_toml(f)};
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{});

  m.def("gains_of", &io::gain_overrides_from, py::arg("path"),
        "The overrides that set another study's gains (every controller key), as --gains-from does.");

  m.def(
      "_simulate",
      [](const Study& s, std::function<void(std::string, std::string, double)> progress) {
        PyHooks h(std::move(progress));
        auto [summary, csv] = run(h, [&] {
          std::string text;
          const workflow::SimulateResult r = workflow::simulate(common(s), h.hooks, &text);
          return std::make_pair(dump(io::summary_json(r.study, r.run)), std::move(text));
        });
        return py::make_tuple(summary, columns(csv));
      },
      py::arg("study"), py::arg("progress") = nullptr);

  m.def(
      "_verify",
      [](const Study& s, std::function<void(std::string, std::string, double)> progress) {
        PyHooks h(std::move(progress));
        workflow::VerifyOptions o;
        o.common = common(s);
        return run(h, [&] { return dump(io::verify_json(workflow::verify(o, h.hooks), s.path)); });
      },
      py::arg("study"), py::arg("progress") = nullptr);

  m.def(
      "_tune",
      [](const Study& s, std::optional<unsigned long> seed, std::optional<int> threads, std::optional<double> max_time,
         std::function<void(std::string, std::string, double)> progress) {
        PyHooks h(std::move(progress));
        workflow::TuneOptions o;
        o.common = common(s);
        o.seed = seed;
        o.threads = threads;
        o.max_time = max_time;
        return run(h, [&] { return dump(workflow::tune(o, h.hooks).report); });
      },
      py::arg("study"), py::arg("seed") = py::none(), py::arg("threads") = py::none(),
      py::arg("max_time") = py::none(), py::arg("progress") = nullptr);

  m.def(
      "_montecarlo",
      [](const Study& s, std::optional<long> samples, std::optional<std::uint64_t> seed, std::optional<int> threads,
         std::function<void(std::string, std::string, double)> progress) {
        PyHooks h(std::move(progress));
        workflow::MonteCarloOptions o;
        o.common = common(s);
        o.samples = samples;
        o.seed = seed;
        o.threads = threads;
        auto [summary, csv] = run(h, [&] {
          const workflow::MonteCarloResult r = workflow::montecarlo(o, h.hooks);
          if (!r.complete) throw workflow::Interrupted();
          std::string text = io::samples_header(r.options);
          for (const auto& rec : r.records) io::append_sample_row(text, rec);
          return std::make_pair(dump(r.summary), std::move(text));
        });
        return py::make_tuple(summary, columns(csv));
      },
      py::arg("study"), py::arg("samples") = py::none(), py::arg("seed") = py::none(), py::arg("threads") = py::none(),
      py::arg("progress") = nullptr);

  m.def(
      "_sweep",
      [](const std::string& path, const std::vector<std::string>& overrides, std::optional<int> threads,
         std::function<void(std::string, std::string, double)> progress) {
        PyHooks h(std::move(progress));
        workflow::SweepOptions o;
        o.common.study = path;
        o.common.sets = overrides;
        o.threads = threads;
        auto [summary, csv] = run(h, [&] {
          const workflow::SweepOutcome r = workflow::sweep(o, h.hooks);
          return std::make_pair(dump(r.summary), io::sweep_csv(r.file, r.runs, r.results));
        });
        return py::make_tuple(summary, columns(csv));
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("threads") = py::none(),
      py::arg("progress") = nullptr);
}
