"""The Python bindings against the chaintune command: the same study gives the same numbers."""

import csv
import json
import math
import os
import signal
import subprocess
import tomllib

import numpy
import pandas
import pytest

import chaintune
from documents import as_file

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("CHAINTUNE_CLI", os.path.join(ROOT, "build", "apps", "chaintune"))
PAPER = os.path.join(ROOT, "studies", "paper", "study.toml")
ROBUSTNESS = os.path.join(ROOT, "studies", "robustness", "study.toml")
TUNING = os.path.join(ROOT, "studies", "tuning", "study.toml")


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def same_cells(text_rows, columns):
    """Every cell of a CSV the CLI wrote against the columns Python got: an empty cell of a
    number column is NaN (not settled, not measured); a column keeps one type whatever the data."""
    header, rows = text_rows[0], text_rows[1:]
    assert list(columns) == header
    for j, name in enumerate(header):
        col = columns[name]
        assert len(col) == len(rows), name
        for i, row in enumerate(rows):
            cell, got = row[j], col[i]
            if isinstance(got, str):  # a text column: the cell as written ("" included)
                assert got == cell, (name, i)
            elif cell == "":
                assert isinstance(got, float) and math.isnan(got), (name, i)
            else:
                assert float(got) == float(cell), (name, i, got, cell)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def numbers_and_nones(doc, path=""):
    """Every (key path, value) of a summary whose value is a number or None."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from numbers_and_nones(v, path + "." + k)
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from numbers_and_nones(v, path + "[%d]" % i)
    elif doc is None or isinstance(doc, (int, float)):
        yield path, doc


def test_not_settled_is_nan_in_a_summary_and_none_is_only_an_absent_text():
    # 3 s is too short to settle: every settling time is missing, which a summary says with NaN,
    # as the tables do; None is left for a text or table that is absent (why a settled subsystem
    # did not settle), never for a number.
    run = chaintune.simulate(chaintune.load_study(PAPER, {"simulation.horizon": 3.0}))
    st = run.summary["settling_time"]
    assert all(isinstance(st[k], float) and math.isnan(st[k]) for k in ("subsystem1", "subsystem2", "overall"))
    assert math.isnan(run.settling_time)
    assert isinstance(run.summary["subsystems"][0]["not_settled"], str)
    assert isinstance(run.summary["diverged_at"], float) and math.isnan(run.summary["diverged_at"])
    nones = [p for p, v in numbers_and_nones(run.summary) if v is None]
    assert nones == [], nones
    settled = chaintune.simulate(chaintune.load_study(PAPER))
    assert settled.summary["subsystems"][0]["not_settled"] is None
    assert all(p.endswith(".not_settled") for p, v in numbers_and_nones(settled.summary) if v is None)
    # verify.json's checks: a check without a bound has NaN, and the table agrees.
    v = chaintune.verify(chaintune.load_study(PAPER, {"simulation.horizon": 3.0}))
    bounds = [c["bound"] for c in v.summary["checks"]]
    assert any(isinstance(b, float) and math.isnan(b) for b in bounds)
    assert all(isinstance(b, float) for b in bounds)
    numpy.testing.assert_array_equal(v.checks["bound"], numpy.array(bounds))


def test_simulate_gives_the_cli_summary_and_trajectory(tmp_path):
    out = tmp_path / "sim"
    r = cli("simulate", PAPER, "--out", str(out), "-q")
    assert r.returncode == 0, r.stderr
    run = chaintune.simulate(chaintune.load_study(PAPER))
    assert as_file(run.summary) == read_json(out / "summary.json")
    same_cells(read_csv(out / "trajectory.csv"), run.trajectory)
    # The columns are NumPy arrays over the library's buffer, and pandas takes them as they are.
    t = run.trajectory["t"]
    assert isinstance(t, numpy.ndarray) and t.dtype == numpy.float64 and not t.flags.owndata
    frame = pandas.DataFrame(run.trajectory)
    assert frame.shape == (len(t), len(run.trajectory))


def test_overrides_are_the_cli_set_values(tmp_path):
    out = tmp_path / "sim"
    sets = ["simulation.horizon=12", "controller.sub1.l=[2,1.5]"]
    args = [a for s in sets for a in ("--set", s)]
    assert cli("simulate", PAPER, *args, "--out", str(out), "-q").returncode == 0
    assert as_file(chaintune.simulate(chaintune.load_study(PAPER, sets)).summary) == read_json(out / "summary.json")


def test_montecarlo_gives_the_rows_of_samples_csv(tmp_path):
    out = tmp_path / "mc"
    r = cli("montecarlo", ROBUSTNESS, "--samples", "200", "--out", str(out), "-q", "--threads", "2")
    assert r.returncode == 0, r.stderr
    mc = chaintune.montecarlo(ROBUSTNESS, samples=200, threads=1)
    same_cells(read_csv(out / "samples.csv"), mc.samples)
    assert mc.samples["index"].dtype == numpy.int64
    assert as_file(mc.summary) == read_json(out / "summary.json")
    assert pandas.DataFrame(mc.samples).shape[0] == 200
    assert mc.not_settled[0] == mc.summary["failure"]["not_settled"]["probability"]
    assert len(repr(mc)) < 200, repr(mc)
    # The worst samples are the CLI's worst/N.toml, and replay their rows.
    assert len(mc.worst) == len(read_json(out / "summary.json")["worst"]) > 0
    assert mc.worst[0].to_toml() == open(out / "worst" / "1.toml").read()
    first = read_json(out / "summary.json")["worst"][0]
    replay = chaintune.simulate(mc.worst[0])
    row = list(mc.samples["index"]).index(first["index"])
    assert replay.settling_time == mc.samples["settling_time"][row] or (
        math.isnan(replay.settling_time) and math.isnan(mc.samples["settling_time"][row]))
    # save() writes what the CLI writes.
    mc.save(tmp_path / "py")
    for f in ("samples.csv", "summary.json", "report.md", "worst/1.toml", "worst/5.toml"):
        assert open(tmp_path / "py" / f).read() == open(out / f).read(), f
    assert os.path.exists(tmp_path / "py" / "report.html")
    with pytest.raises(chaintune.InputError):
        mc.save(tmp_path / "py")  # not empty: force=True replaces
    mc.save(tmp_path / "py", force=True)


def test_montecarlo_verify_false_skips_the_verdict_and_keeps_the_samples(tmp_path):
    out = tmp_path / "mc"
    assert cli("montecarlo", ROBUSTNESS, "--samples", "16", "--no-verify", "--out", str(out), "-q").returncode == 0
    skipped = chaintune.montecarlo(ROBUSTNESS, samples=16, verify=False)
    assert skipped.summary["nominal_verdict"].startswith("not run")
    assert as_file(skipped.summary) == read_json(out / "summary.json")
    # save() refuses a folder that holds the study it ran, as --out does (force would remove it).
    home = tmp_path / "home"
    home.mkdir()
    (home / "study.toml").write_text(open(ROBUSTNESS).read())
    mine = chaintune.montecarlo(home / "study.toml", samples=4, verify=False)
    with pytest.raises(chaintune.InputError, match="study.toml"):
        mine.save(home, force=True)
    assert (home / "study.toml").read_text() == open(ROBUSTNESS).read()
    verified = chaintune.montecarlo(ROBUSTNESS, samples=16)
    assert not verified.summary["nominal_verdict"].startswith("not run")
    assert list(verified.samples) == list(skipped.samples)
    for name in verified.samples:
        a, b = verified.samples[name], skipped.samples[name]
        floats = isinstance(a, numpy.ndarray) and a.dtype.kind == "f"
        assert numpy.array_equal(a, b, equal_nan=floats) if isinstance(a, numpy.ndarray) else a == b, name
    with pytest.raises(TypeError):
        chaintune.montecarlo(ROBUSTNESS, samples=2, verify="no")


def test_verify_gives_verify_json(tmp_path):
    out = tmp_path / "verify"
    sets = ["simulation.horizon=20"]
    assert cli("verify", PAPER, "--set", sets[0], "--out", str(out), "-q").returncode == 0
    v = chaintune.verify(chaintune.load_study(PAPER, sets))
    want = read_json(out / "verify.json")
    assert as_file(v.summary) == want
    assert v.passed == (want["verdict"] == "pass") and v.verdict == want["verdict"]
    deciding = [c for c in want["checks"] if c["kind"] in ("a priori", "a posteriori") and c["status"] == "fail"]
    assert as_file(v.failing()) == deciding and (not v.passed) == bool(deciding)
    assert v.checks["value"].dtype == numpy.float64 and v.checks["subsystem"].dtype == numpy.int64
    assert len(v.checks["id"]) == len(want["checks"])
    assert pandas.DataFrame(v.checks).shape == (len(want["checks"]), 9)


def test_tune_gives_the_cli_gains(tmp_path):
    sets = ["simulation.horizon=30", 'tune.global_algorithm="direct_l"', "tune.global_evaluations=20",
            "tune.local_evaluations=6", "tune.rounds=1", "tune.adversary_evaluations=4",
            "tune.adversary.initial_half_width=[0,0,0,0,0]", "tune.certificate_samples=0"]
    out = tmp_path / "tune"
    args = [a for s in sets for a in ("--set", s)]
    r = cli("tune", TUNING, *args, "--out", str(out), "-q", "--threads", "2")
    assert r.returncode == 0, r.stderr
    got = chaintune.tune(chaintune.load_study(TUNING, sets), threads=1)
    want = read_json(out / "tune.json")
    for key in ("best", "worst_case", "evaluations", "certificate", "lower_bound"):
        assert as_file(got.summary[key]) == want[key], key
    assert got.best == want["best"] and got.objective == want["worst_case"]["objective"]
    # history.csv as columns, and the tuned study as tuned.toml: saved and run by the CLI, it
    # gives what Python gives.
    rows = read_csv(out / "history.csv")
    timing = rows[0].index("elapsed_s")  # a measurement: the only column that differs
    same_cells([r[:timing] + r[timing + 1:] for r in rows], {k: v for k, v in got.history.items() if k != "elapsed_s"})
    assert got.history["evaluation"].dtype == numpy.int64 and got.history["phase"].dtype == object
    assert got.study.to_toml() == open(out / "tuned.toml").read()
    got.study.save(tmp_path / "tuned.toml")
    sim = tmp_path / "sim"
    assert cli("simulate", str(tmp_path / "tuned.toml"), "-q", "--out", str(sim)).returncode == 0
    assert as_file(chaintune.simulate(got.study).summary) == read_json(sim / "summary.json")
    assert got.study.gains["sub2.l3"] == got.best["sub2.l3"]


def test_sweep_gives_runs_csv(tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'[sweep]\ntitle = "two periods"\nstudy = "{PAPER}"\nset = ["simulation.horizon=15"]\n'
                     '[sweep.axis]\nkey = "simulation.control_period"\nvalues = [0.001, 0.002]\n'
                     '[[sweep.variant]]\nname = "paper"\n')
    out = tmp_path / "out"
    r = cli("sweep", str(sweep), "--out", str(out), "-q")
    assert r.returncode == 0, r.stderr
    s = chaintune.sweep(str(sweep))
    same_cells(read_csv(out / "runs.csv"), s.runs)
    assert as_file(s.summary) == read_json(out / "summary.json")


def test_bad_input_raises_the_cli_line_with_its_key():
    bad = "controller.sub1.l=[2,-1]"
    r = cli("simulate", PAPER, "--set", bad)
    assert r.returncode == 2
    with pytest.raises(chaintune.InputError) as e:
        chaintune.load_study(PAPER, [bad])
    assert r.stderr.strip() == "chaintune: " + str(e.value)
    assert e.value.key == "controller.sub1.l" and e.value.file == "--set"
    assert isinstance(e.value, ValueError)
    with pytest.raises(chaintune.InputError, match="montecarlo"):
        chaintune.montecarlo(PAPER)  # no [montecarlo] section


def test_progress_reaches_python_and_ctrl_c_stops_the_run():
    # The stop is injected at a deterministic point: the first progress call raises SIGINT, as
    # Ctrl-C would; the run must stop at its next progress check, not run to its horizon.
    calls = []

    def progress(label, what, fraction):
        calls.append((label, what, fraction))
        if len(calls) == 1:
            signal.raise_signal(signal.SIGINT)

    study = chaintune.load_study(PAPER, ["simulation.horizon=4000"])
    with pytest.raises(KeyboardInterrupt):
        chaintune.simulate(study, progress=progress)
    assert calls and calls[0][0] == "simulate"
    assert len(calls) <= 2 and calls[-1][2] < 0.01, calls
    # Afterwards Python and the library work as before.
    assert chaintune.simulate(chaintune.load_study(PAPER, ["simulation.horizon=5"])).summary


def test_ctrl_c_stops_a_monte_carlo_run():
    calls = []

    def progress(label, what, fraction):
        calls.append(fraction)
        signal.raise_signal(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        chaintune.montecarlo(ROBUSTNESS, samples=100000, threads=1, progress=progress)
    assert calls and max(calls) < 0.05, calls


@pytest.mark.parametrize("threads", [1, 2])
def test_ctrl_c_stops_a_long_run_at_its_next_check(threads):
    # verify on a 2000 s horizon (one thread) and a long Monte Carlo run (two) take minutes; SIGINT
    # at the first progress report must end them
    # there: the runs (on oneTBB workers) read the stop, so nothing reports progress again.
    calls = []

    def progress(label, what, fraction):
        calls.append(what)
        if len(calls) == 1:
            signal.raise_signal(signal.SIGINT)

    study = chaintune.load_study(PAPER, ["simulation.horizon=2000"])
    with pytest.raises(KeyboardInterrupt):
        if threads == 1:
            chaintune.verify(study, progress=progress)
        else:
            chaintune.montecarlo(ROBUSTNESS, samples=100000, threads=threads, progress=progress)
    assert len(calls) == 1, calls


def fresh_python(code, timeout=120):
    """`code` in a new interpreter (no numpy imported yet, nothing warmed up)."""
    env = dict(os.environ)
    return subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True, timeout=timeout,
                          env=env, cwd=ROOT)


def test_two_threads_make_their_first_calls_at_once_without_deadlock():
    code = (
        "import threading, chaintune\n"
        "out = []\n"
        "def go():\n"
        "    out.append(chaintune.simulate(chaintune.load_study(%r, ['simulation.horizon=3'])).summary['t_end'])\n"
        "ts = [threading.Thread(target=go) for _ in range(2)]\n"
        "[t.start() for t in ts]\n"
        "[t.join() for t in ts]\n"
        "import sys\n"
        "assert 'numpy' in sys.modules\n"
        "print(out)\n" % PAPER)
    for _ in range(5):
        r = fresh_python(code)
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == "[3.0, 3.0]"


def test_no_python_call_crashes_the_interpreter():
    code = (
        "import chaintune\n"
        "s = chaintune.Study.__new__(chaintune.Study)\n"
        "repr(s)\n"
        "for f in (lambda: s.overrides, lambda: s.path, lambda: chaintune.simulate(s)):\n"
        "    try:\n"
        "        f()\n"
        "    except (AttributeError, TypeError, ValueError):\n"
        "        pass\n"
        "print('alive')\n")
    r = fresh_python(code)
    assert r.returncode == 0 and r.stdout.strip() == "alive", (r.returncode, r.stderr)


def test_paths_and_seeds_are_checked_as_the_cli_checks_them():
    with pytest.raises(TypeError):
        chaintune.load_study(None)
    with pytest.raises(ValueError, match="NUL"):
        chaintune.load_study(PAPER + "\0.toml")
    with pytest.raises(TypeError):
        chaintune.load_study(PAPER, "simulation.horizon=3")  # one string, not a list of them
    import pathlib
    assert chaintune.load_study(pathlib.Path(PAPER)).path == PAPER
    for f in (lambda: chaintune.tune(TUNING, seed=2**63), lambda: chaintune.montecarlo(ROBUSTNESS, samples=2, seed=2**64 - 1)):
        with pytest.raises(chaintune.InputError) as e:
            f()
        assert e.value.key == "seed"
    with pytest.raises((TypeError, OverflowError)):
        chaintune.montecarlo(ROBUSTNESS, samples=2, seed=-1)
    # A wrong type names the public call and the argument, never the extension's own functions.
    for call, words in ((lambda: chaintune.montecarlo(ROBUSTNESS, samples="2"), "chaintune.montecarlo: samples"),
                        (lambda: chaintune.tune(TUNING, max_time="1"), "chaintune.tune: max_time"),
                        (lambda: chaintune.verify(PAPER, threads=1.5), "chaintune.verify: threads"),
                        (lambda: chaintune.simulate(123), "a study must be a chaintune.Study")):
        with pytest.raises(TypeError) as e:
            call()
        assert words in str(e.value) and "_chaintune" not in str(e.value) and "_montecarlo" not in str(e.value)


def test_input_errors_keep_file_key_and_line_when_rethrown(tmp_path):
    (tmp_path / "bad.toml").write_text("[simulation\nhorizon = 1\n")
    (tmp_path / "mc.toml").write_text(
        "[simulation]\nhorizon = 4\ncontrol_period = 0.002\n[montecarlo]\nsamples = 4\nseed = 1\n"
        "[montecarlo.vary]\n\"simulation.control_period\" = { dist = \"choice\", values = [0.002, 0.003] }\n")
    cases = [
        (lambda: chaintune.load_study(tmp_path / "none.toml"), str(tmp_path / "none.toml"), "STUDY", 0),
        (lambda: chaintune.load_study(tmp_path / "bad.toml"), str(tmp_path / "bad.toml"), "", 1),
        (lambda: chaintune.montecarlo(tmp_path / "mc.toml", samples=4), str(tmp_path / "mc.toml"),
         "simulation.horizon", 0),
        (lambda: chaintune.tune(TUNING, max_time=-1), TUNING, "--max-time", 0),
        (lambda: chaintune.sweep(os.path.join(ROOT, "studies", "sampling", "sweep.toml"), ["controller.sub1.l=[1,-1]"]),
         "--set", "controller.sub1.l", 1),
    ]
    for call, file, key, line in cases:
        with pytest.raises(chaintune.InputError) as e:
            call()
        assert (e.value.file, e.value.key, e.value.line) == (file, key, line), str(e.value)
        assert "<study>" not in str(e.value)


def test_the_example_notebook_runs_and_draws_real_figures(tmp_path):
    # Executed headless as a user would run it (nbclient, the kernel of this interpreter); every
    # cell must run, and each figure must be a real image: a PNG of the size asked for, with
    # drawn content (many distinct colours), not a blank canvas.
    import base64
    import io

    import matplotlib.image
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(os.path.join(ROOT, "examples", "paper.ipynb"), as_version=4)
    os.environ["CHAINTUNE_ROOT"] = ROOT
    os.environ["PYDEVD_DISABLE_FILE_VALIDATION"] = "1"
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors, errors
    images = [o["data"]["image/png"] for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if "data" in o and "image/png" in o["data"]]
    assert len(images) == 2
    for png in images:
        pixels = matplotlib.image.imread(io.BytesIO(base64.b64decode(png)), format="png")
        assert pixels.shape[0] > 300 and pixels.shape[1] > 600
        colours = numpy.unique(pixels.reshape(-1, pixels.shape[-1]).round(2), axis=0)
        assert len(colours) > 20, len(colours)


# ---- studies and gains as values ---------------------------------------------------------------

def test_a_study_is_read_once_and_is_a_value(tmp_path):
    copy = tmp_path / "paper.toml"
    copy.write_text(open(PAPER).read())
    s = chaintune.Study.load(copy)
    before = chaintune.simulate(s).summary
    copy.write_text("[simulation\n")  # the file changes after loading: the study does not
    assert as_file(chaintune.simulate(s).summary) == as_file(before)
    assert s.path == str(copy) and s.overrides == ()
    with pytest.raises(TypeError):
        chaintune.Study()  # made by load or from_toml only
    t = s.with_overrides({"simulation.horizon": 20.0})
    assert s.overrides == () and t.overrides == ("simulation.horizon=20.0",)  # a new value
    assert "horizon = 20.0" in t.to_toml() and "horizon = 40.0" in s.to_toml()
    assert repr(t) == "<chaintune.Study " + str(copy) + " with 1 override>"


def test_overrides_are_python_values_and_match_the_cli(tmp_path):
    s = chaintune.load_study(PAPER).with_overrides({"simulation.horizon": 20, "target.c": numpy.array([1.5, 0.0]),
                                                     "simulation.mode": "continuous", "verify.disturbance_extremes": False,
                                                     "imperfections.delay_periods": numpy.int64(0)})
    same = chaintune.load_study(PAPER, ["simulation.horizon=20", "target.c=[1.5, 0.0]", "simulation.mode=continuous",
                                        "verify.disturbance_extremes=false", "imperfections.delay_periods=0"])
    assert s == same
    out = tmp_path / "cli"
    r = cli("simulate", PAPER, "-q", "--out", str(out), "--set", "simulation.horizon=20", "--set", "target.c=[1.5, 0.0]",
            "--set", "simulation.mode=continuous", "--set", "verify.disturbance_extremes=false")
    assert r.returncode == 0, r.stderr
    assert as_file(chaintune.simulate(s).summary) == read_json(out / "summary.json")
    with pytest.raises(TypeError, match="simulation.horizon"):
        chaintune.load_study(PAPER).with_overrides({"simulation.horizon": object()})
    with pytest.raises(chaintune.InputError, match="simulation.horizon: expected a finite number > 0"):
        chaintune.load_study(PAPER).with_overrides({"simulation.horizon": float("nan")})


def test_a_type_change_drops_the_old_types_keys():
    s = chaintune.load_study(PAPER).with_overrides({"target.type": "lane_change"})
    target = tomllib.loads(s.to_toml())["target"]
    assert target["type"] == "lane_change" and "amplitude" not in target and target["duration"] > 0
    assert chaintune.simulate(s).summary["t_end"] == 40.0


def test_gains_have_one_flat_spelling_everywhere(tmp_path):
    s = chaintune.load_study(PAPER)
    g = s.gains
    assert list(g)[:4] == ["k", "sub1.l1", "sub1.l2", "sub1.b"]
    assert g["k"] == pytest.approx(-2 / 7) and g["sub2.l3"] == 1.0
    t = s.with_gains({"sub2.l1": 2.0, "sub1.delta": 1.5})
    assert t.gains["sub2.l1"] == 2.0 and t.gains["sub1.delta"] == 1.5 and t.gains["sub2.l2"] == 1.0
    # The same element keys on the command line, and the same numbers.
    out = tmp_path / "cli"
    r = cli("simulate", PAPER, "-q", "--out", str(out), "--set", "controller.sub2.l1=2.0", "--set",
            "controller.sub1.delta=1.5")
    assert r.returncode == 0, r.stderr
    assert as_file(chaintune.simulate(t).summary) == read_json(out / "summary.json")
    assert t == s.with_overrides({"controller.sub2.l[0]": 2.0, "controller.sub1.delta": 1.5})
    with pytest.raises(chaintune.InputError, match="sub2.l4: expected a gain of the study"):
        s.with_gains({"sub2.l4": 1.0})


def test_a_saved_study_runs_the_same_through_the_cli(tmp_path):
    s = chaintune.load_study(PAPER).with_gains({"sub2.l2": 1.7}).with_overrides({"simulation.horizon": 12.0})
    s.save(tmp_path / "s.toml")
    out = tmp_path / "cli"
    r = cli("simulate", str(tmp_path / "s.toml"), "-q", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert as_file(chaintune.simulate(s).summary) == read_json(out / "summary.json")
    text = open(PAPER).read()
    assert chaintune.Study.from_toml(text) == chaintune.load_study(PAPER)
    with pytest.raises(chaintune.InputError, match="<toml>:1"):
        chaintune.Study.from_toml("[simulation\n")


# ---- the class, the search and the sweep in code -----------------------------------------------

def test_a_sweep_in_code_is_the_sweep_file_of_the_cli(tmp_path):
    s = chaintune.load_study(PAPER, {"simulation.horizon": 10.0})
    got = chaintune.sweep(s, {"sub2.l1": [0.5, 1.0, 2.0]})
    s.save(tmp_path / "study.toml")
    (tmp_path / "sweep.toml").write_text('[sweep]\nstudy = "study.toml"\n[sweep.axis]\nkey = "controller.sub2.l1"\n'
                                         "values = [0.5, 1.0, 2.0]\n")
    out = tmp_path / "cli"
    r = cli("sweep", str(tmp_path / "sweep.toml"), "-q", "--out", str(out))
    assert r.returncode == 0, r.stderr
    same_cells(read_csv(out / "runs.csv"), got.runs)
    assert got.runs["controller.sub2.l1"].dtype == numpy.float64 and \
        list(got.runs["controller.sub2.l1"]) == [0.5, 1.0, 2.0]
    # An array element is an axis too.
    el = chaintune.sweep(s, {"target.omega[1]": [0.2, 0.4]})
    assert len(el.runs["index"]) == 2 and repr(el) == "<chaintune.Sweep 2 runs>"
    # Its summary names the caller's study, not the temporary files it ran from.
    assert got.summary["study"] == PAPER and got.summary["sweep"] == "chaintune.sweep(axis)"
    assert "chaintune-sweep-" not in json.dumps(got.summary, default=str)
    # overrides apply to every run with an axis too: the same as the study with them.
    short = chaintune.sweep(PAPER, {"sub2.l1": [0.5, 1.0]}, overrides={"simulation.horizon": 10.0})
    same_cells(read_csv(out / "runs.csv")[:3], short.runs)


def test_the_class_and_the_search_are_python_values(tmp_path):
    vary = {"initial.e1": {"dist": "uniform", "lo": 2.0, "hi": 3.0},
            "target.omega[1]": {"dist": "choice", "values": [0.2, 0.3]}}
    got = chaintune.montecarlo(PAPER, samples=12, vary=vary, verify=False, threads=1)
    (tmp_path / "mc.toml").write_text(open(PAPER).read() + '\n[montecarlo]\n[montecarlo.vary]\n'
                                      '"initial.e1" = { dist = "uniform", lo = 2.0, hi = 3.0 }\n'
                                      '"target.omega[1]" = { dist = "choice", values = [0.2, 0.3] }\n')
    out = tmp_path / "mc"
    r = cli("montecarlo", str(tmp_path / "mc.toml"), "--samples", "12", "--no-verify", "-q", "--out", str(out))
    assert r.returncode == 0, r.stderr
    same_cells(read_csv(out / "samples.csv"), got.samples)
    # The search: free gains replace [tune.free]; a wrong shape is a TypeError.
    t = chaintune.tune(TUNING, free={"sub2.l1": (0.5, 3.0)}, max_time=2, threads=1,
                       sampled=0)
    assert list(t.best) == ["sub2.l1"] and 0.5 <= t.best["sub2.l1"] <= 3.0
    with pytest.raises(TypeError):
        chaintune.tune(TUNING, free=[("sub2.l1", 0.5, 3.0)])
    with pytest.raises(TypeError):
        chaintune.montecarlo(PAPER, vary={"initial.e1": 2.0})


def test_progress_true_shows_a_bar_that_ends_at_100_percent(capsys):
    run = chaintune.simulate(chaintune.load_study(PAPER, {"simulation.horizon": 3.0}), progress=True)
    assert run.summary["t_end"] == 3.0
    err = capsys.readouterr().err
    assert "simulate: 100%" in err, err[-300:]
    with pytest.raises(TypeError):
        chaintune.simulate(PAPER, progress="yes")
    v = chaintune.verify(chaintune.load_study(PAPER, {"simulation.horizon": 5.0}), threads=1, progress=True)
    assert "verify: 100%" in capsys.readouterr().err and v.verdict in ("pass", "fail")


# ---- stubs and docstrings ------------------------------------------------------------------------

def _stub():
    import ast
    path = os.path.join(os.path.dirname(chaintune.__file__), "__init__.pyi")
    return ast.parse(open(path).read())


def _params(args):
    names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
    return names


def test_the_stubs_match_the_module():
    import ast
    import inspect
    tree = _stub()
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    assigned = {t.id for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign))
                for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
    for name in chaintune.__all__:
        assert name in functions or name in classes or name in assigned, name + " has no stub"
    for name, node in functions.items():
        real = getattr(chaintune, name)
        if name == "gains_of":  # the extension's: pybind11 gives no signature to inspect
            continue
        assert _params(node.args) == list(inspect.signature(real).parameters), name
    for name, node in classes.items():
        real = getattr(chaintune, name)
        stubbed = {m.name for m in node.body if isinstance(m, ast.FunctionDef)} - {"__init__"}
        public = {m for m in dir(real) if not m.startswith("_") and m not in getattr(real, "__slots__", ())}
        if name == "InputError":
            public = set()  # a ValueError: its attributes are set per instance
        assert stubbed == public, (name, stubbed ^ public)
        for m in node.body:
            if isinstance(m, ast.FunctionDef) and m.name != "__init__" and not any(
                    isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list):
                target = inspect.unwrap(getattr(real, m.name))
                expected = list(inspect.signature(target).parameters)
                got = _params(m.args)
                assert got[1:] == expected[1:] if expected and expected[0] in ("self", "cls") else got[1:] == expected, \
                    (name, m.name, got, expected)
            if isinstance(m, ast.FunctionDef) and m.name == "__init__" and "__init__" in vars(real) and name != "Study":
                assert _params(m.args) == list(inspect.signature(real.__init__).parameters), (name, "__init__")


def test_every_public_call_documents_its_parameters_and_returns():
    for name in ("load_study", "simulate", "verify", "tune", "montecarlo", "sweep"):
        doc = getattr(chaintune, name).__doc__
        assert "Parameters\n    ----------" in doc and "Returns\n    -------" in doc, name
    for cls in (chaintune.Study, chaintune.SimulateResult, chaintune.Verification, chaintune.TuneResult,
                chaintune.MonteCarloResult, chaintune.Sweep, chaintune.InputError):
        assert cls.__doc__ and len(cls.__doc__) > 40, cls
    import pydoc
    text = pydoc.render_doc(chaintune.tune, renderer=pydoc.plaintext)
    assert "Parameters" in text and "Returns" in text and "max_time" in text


def test_a_monte_carlo_advances_by_lane_group_and_reaches_100_percent():
    # 256 samples are one chunk: the fraction must move inside it, as each lane group ends.
    fractions = []
    mc = chaintune.montecarlo(ROBUSTNESS, samples=256, threads=2, verify=False,
                              progress=lambda label, what, f: fractions.append(f))
    inside = {round(f, 6) for f in fractions if 0.0 < f < 1.0}
    assert len(inside) >= 4, sorted(inside)
    assert max(fractions) == 1.0 and fractions == sorted(fractions)  # never backwards
    assert len(mc.samples["index"]) == 256


def test_an_in_code_sweep_names_its_axis_not_its_temporary_files():
    with pytest.raises(chaintune.InputError) as e:
        chaintune.sweep(PAPER, {"simulation.control_period": [0.001, float("nan")]})
    message = str(e.value)
    assert message.startswith("chaintune.sweep(axis): sweep.axis.values: expected numbers (not nan)"), message
    assert "chaintune-sweep-" not in message and e.value.file == "chaintune.sweep(axis)" and e.value.line == 0
    with pytest.raises(chaintune.InputError) as e:  # a run refused: named by the axis value it ran at
        chaintune.sweep(PAPER, {"simulation.control_period": [0.001, -1.0]})
    message = str(e.value)
    assert message.startswith("chaintune.sweep(axis): ") and "simulation.control_period = -1.0" in message, message
    assert "chaintune-sweep-" not in message


def test_a_study_keeps_its_folder_when_the_working_directory_changes(tmp_path, monkeypatch):
    # A recorded (CSV) target named relative to the study file: found after a chdir as before it.
    monkeypatch.chdir(ROOT)
    s = chaintune.Study.load(os.path.join("studies", "recorded", "study.toml"), {"simulation.horizon": 2.0})
    here = chaintune.simulate(s).summary["t_end"]
    monkeypatch.chdir(tmp_path)
    assert chaintune.simulate(s).summary["t_end"] == here == 2.0

