"""chaintune from Python: the finite-time switching tracking controller's workflows.

    import chaintune, pandas
    study = chaintune.Study.load("studies/paper/study.toml").with_overrides({"simulation.horizon": 20.0})
    run = chaintune.simulate(study)               # run.settling_time (s), run.trajectory (columns)
    pandas.DataFrame(run.trajectory).plot(x="t", y=["e1", "e2"])
    mc = chaintune.montecarlo("studies/robustness/study.toml", samples=200, progress=True)
    mc.not_settled                                # (fraction, (lo, hi))

Every call runs the same code as the chaintune command of the same name and gives the same
numbers. Studies are values (Study); each call returns a result object (SimulateResult,
Verification, TuneResult, MonteCarloResult, Sweep). Tables are dicts of 1-D NumPy arrays, one
per column with one dtype, named as the CLI's CSV columns; NaN is "not settled". Bad input raises
chaintune.InputError (a ValueError) with the CLI's one-line message and .file, .key, .line.
Ctrl-C stops a run at its next progress check and raises KeyboardInterrupt. ``progress=True``
shows a progress bar; a callable is called as (label, what, fraction). See docs/python.md.
"""

import json
import math
import numbers
import os
from collections.abc import Mapping
from typing import Callable, Dict, Optional, Sequence, Tuple, Union

import numpy

from ._chaintune import InputError, gains_of, __version__
from . import _chaintune as _c

__all__ = ["__version__", "InputError", "Study", "gains_of", "load_study", "simulate", "verify", "tune", "montecarlo",
           "sweep", "SimulateResult", "Verification", "TuneResult", "MonteCarloResult", "Sweep", "Run", "MonteCarlo"]

Progress = Union[None, bool, Callable[[str, str, float], None]]


def _number(x) -> float:
    """A result's number as a float (NaN: not settled, not measured)."""
    return math.nan if x is None else float(x)


def _seconds(x: float) -> str:
    return "not settled" if math.isnan(x) else "%.3g s" % x


def _rows(table: Dict[str, object]) -> int:
    return len(next(iter(table.values()))) if table else 0


class SimulateResult:
    """One closed-loop run (``chaintune simulate``).

    Attributes
    ----------
    summary : dict
        summary.json as a dict: settling times (s; NaN: not settled), peak torques, residual
        bands (names as docs/outputs.md's table of quantities).
    trajectory : dict of str to numpy.ndarray
        trajectory.csv as columns (``t`` in s, the error state, the torques), one dtype each.
    """

    __slots__ = ("summary", "trajectory")

    def __init__(self, summary: dict, trajectory: Dict[str, object]):
        self.summary, self.trajectory = summary, trajectory

    @property
    def settling_time(self) -> float:
        """Overall settling time in s: the later subsystem's; NaN when not settled."""
        return _number(self.summary["settling_time"]["overall"])

    @property
    def settling_times(self) -> Tuple[float, float]:
        """Settling times of subsystems 1 and 2 in s (NaN: not settled)."""
        st = self.summary["settling_time"]
        return _number(st["subsystem1"]), _number(st["subsystem2"])

    @property
    def diverged(self) -> bool:
        return bool(self.summary["diverged"])

    def __repr__(self):
        s1, s2 = self.settling_times
        return "<chaintune.SimulateResult settling_time=%s (subsystems: %s, %s)%s, %d rows>" % (
            _seconds(self.settling_time), _seconds(s1), _seconds(s2), ", diverged" if self.diverged else "",
            _rows(self.trajectory))


Run = SimulateResult  # the name before 0.2


class Verification:
    """Theorem 5's conditions on a study (``chaintune verify``): a priori from the gains, a
    posteriori on simulated runs.

    Attributes
    ----------
    summary : dict
        verify.json as a dict (a missing value or bound is NaN).
    passed : bool
        The verdict: every deciding check (kind "a priori" or "a posteriori") passes.
    verdict : str
        "pass" or "fail".
    checks : dict of str to numpy.ndarray
        One row per check: ``id``, ``kind``, ``status`` ("pass", "fail", "warn", "info"),
        ``subsystem`` (int64: 1, 2, or 0 for none), ``value`` and ``bound`` (float64, NaN where
        the check has none), ``relation``, ``source`` (the paper's equation), ``detail``.
    """

    __slots__ = ("summary", "checks", "_deciding")

    def __init__(self, summary: dict, checks: Dict[str, object], deciding: Sequence[int] = ()):
        self.summary, self.checks, self._deciding = summary, checks, tuple(deciding)

    @property
    def verdict(self) -> str:
        return self.summary["verdict"]

    @property
    def passed(self) -> bool:
        return self.summary["verdict"] == "pass"

    def failing(self) -> list:
        """The checks that decide the verdict and fail (dicts, as verify.json has them), as the
        library's report finds them."""
        return [self.summary["checks"][i] for i in self._deciding]

    def __repr__(self):
        f = self.failing()
        return "<chaintune.Verification %s: %d checks%s>" % (
            self.verdict, len(self.summary["checks"]), "" if not f else ", failing " + ", ".join(c["id"] for c in f))


class TuneResult:
    """A gain search (``chaintune tune``).

    Attributes
    ----------
    summary : dict
        tune.json as a dict (a missing number is NaN; an absent table, None).
    best : dict of str to float
        The tuned gains, named as :attr:`Study.gains` names them.
    objective : float
        The best design's objective (s): its worst settling cost over the scenarios W.
    claimed_settling_time : float
        The worst settling time over W the design claims (s; NaN: not settled).
    history : dict of str to numpy.ndarray
        history.csv: one row per evaluation (``evaluation``, ``phase``, ``objective``, the free
        gains, ...), one dtype per column; NaN where a value does not apply.
    certificate : dict or None
        The Monte Carlo certificate of the claimed settling time (tune.json's ``certificate``:
        ``{"none": reason}`` when the study has no class to certify it on).
    study : Study
        The study with the tuned gains (tuned.toml): ``study.save(path)`` writes it.
    front : list or None
        The Pareto front's designs, for ``objective = "front"``.
    """

    __slots__ = ("summary", "history", "study")

    def __init__(self, summary: dict, history: Dict[str, object], study: "Study"):
        self.summary, self.history, self.study = summary, history, study

    @property
    def best(self) -> Dict[str, float]:
        return dict(self.summary["best"])

    @property
    def objective(self) -> float:
        return _number(self.summary["worst_case"]["objective"])

    @property
    def claimed_settling_time(self) -> float:
        return _number(self.summary["worst_case"].get("claimed_settling_time"))

    @property
    def certificate(self) -> Optional[dict]:
        return self.summary.get("certificate")

    @property
    def front(self) -> Optional[list]:
        return self.summary.get("front")

    def __repr__(self):
        return "<chaintune.TuneResult objective=%s, %d evaluations, best %s>" % (
            _seconds(self.objective), _rows(self.history),
            ", ".join("%s=%.4g" % kv for kv in self.best.items()))


class MonteCarloResult:
    """A Monte Carlo study (``chaintune montecarlo``).

    Attributes
    ----------
    summary : dict
        summary.json as a dict (a settling percentile not reached is NaN).
    samples : dict of str to numpy.ndarray
        samples.csv: one row per sample, one dtype per column; NaN is "not settled".
    not_settled : tuple of (float, (float, float))
        The fraction of samples that did not settle, with its confidence interval (Clopper-Pearson).
    worst : list of Study
        The worst samples as studies (worst/N.toml), worst first: ``simulate`` replays each.
    """

    __slots__ = ("summary", "samples", "worst", "_run")

    def __init__(self, summary: dict, samples: Dict[str, object], worst: list, run=None):
        self.summary, self.samples, self.worst, self._run = summary, samples, worst, run

    def save(self, path, force: bool = False) -> None:
        """Writes what ``chaintune montecarlo --out PATH`` writes for this run: samples.csv,
        summary.json, report.md, report.html, worst/ and the figures.

        Parameters
        ----------
        path : str or os.PathLike
            The output folder (made if absent; a non-empty one needs ``force``).
        force : bool, optional
            Replace the outputs of a folder that holds some.
        """
        if self._run is None:
            raise TypeError("this MonteCarloResult was not made by chaintune.montecarlo")
        _c._save_montecarlo(self._run, _path(path), bool(force))

    @property
    def not_settled(self) -> Tuple[float, Tuple[float, float]]:
        f = self.summary["failure"]["not_settled"]
        return float(f["probability"]), (float(f["lo"]), float(f["hi"]))

    def __repr__(self):
        p, (lo, hi) = self.not_settled
        p50 = self.summary["settling_time"]["overall"]["p50"]["value"]
        return "<chaintune.MonteCarloResult %d samples: settling p50 %s, not settled %.1f%% [%.1f, %.1f]>" % (
            _rows(self.samples), _seconds(_number(p50)), 100 * p, 100 * lo, 100 * hi)


MonteCarlo = MonteCarloResult  # the name before 0.2


class Sweep:
    """Runs of one study across variants and the values of one key (``chaintune sweep``).

    Attributes
    ----------
    summary : dict
        summary.json as a dict (a value not measured is NaN).
    runs : dict of str to numpy.ndarray
        runs.csv: one row per run (variant, value, settling times in s with NaN for not
        settled, peak torques), one dtype per column.
    """

    __slots__ = ("summary", "runs")

    def __init__(self, summary: dict, runs: Dict[str, object]):
        self.summary, self.runs = summary, runs

    def __repr__(self):
        return "<chaintune.Sweep %d runs>" % _rows(self.runs)


def _path(path) -> str:
    """A file path as the CLI takes one: str or os.PathLike, no NUL."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError("a study path must be a str or os.PathLike, got " + type(path).__name__)
    text = os.fspath(path)
    if not isinstance(text, str):
        raise TypeError("a study path must be text, got bytes")
    if "\0" in text:
        raise ValueError("a study path cannot hold a NUL character: " + repr(text))
    return text


def _toml_value(key: str, value) -> str:
    """A Python value as the TOML value an override takes: numbers, booleans, strings and
    (nested) sequences of them, NumPy scalars and arrays included."""
    if isinstance(value, (bool, numpy.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        x = float(value)
        if math.isnan(x):
            return "nan"  # refused by the loader, which names the key
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")  # a TOML basic string (no raw DEL)
    if isinstance(value, numpy.ndarray) and value.ndim == 0:
        return _toml_value(key, value.item())
    if isinstance(value, (list, tuple, numpy.ndarray)):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    if isinstance(value, Mapping):
        return _inline_table(key, value)
    raise TypeError(key + ": a number, a boolean, a string, a list or a mapping of them, got " + type(value).__name__)


def _override_strings(overrides) -> Tuple[str, ...]:
    """Overrides as --set takes them: a mapping of key paths to Python values, or a sequence of
    "key.path=value" strings (a TOML value after the =)."""
    if isinstance(overrides, Mapping):
        out = []
        for key, value in overrides.items():
            if not isinstance(key, str):
                raise TypeError("an override's key must be a str key path, got " + type(key).__name__)
            out.append(key + "=" + _toml_value(key, value))
        return tuple(out)
    if isinstance(overrides, str):
        raise TypeError("overrides must be a mapping {\"key.path\": value} or a sequence of \"key.path=value\" "
                        "strings, not one string")
    out = tuple(overrides)
    for o in out:
        if not isinstance(o, str):
            raise TypeError("an override must be a \"key.path=value\" string, got " + type(o).__name__)
    return out


class Study:
    """A study: a study file's TOML, read once, with overrides.

    A value: every change gives a new Study, and every call runs exactly what the CLI runs on
    the same file with the same ``--set`` overrides. Make one with :meth:`Study.load` (a file),
    :meth:`Study.from_toml` (a text) or :func:`load_study`; change it with
    :meth:`with_overrides` and :meth:`with_gains`; write it with :meth:`save`.

    Attributes
    ----------
    path : str or None
        The study file (None for a study made from a text).
    overrides : tuple of str
        The overrides so far, as ``--set`` takes them (``"simulation.horizon=20.0"``).
    gains : dict of str to float
        The controller's gains in the flat spelling of ``[tune.free]``:
        ``{"k": ..., "sub1.l1": ..., "sub2.delta": ...}`` (``l_i`` 1-based, ``beta_i`` 0-based,
        beta only when given explicitly).
    """

    __slots__ = ("_name", "_path", "_text", "_dir", "_overrides", "_resolved")

    def __init__(self, *args, **kwargs):
        raise TypeError("make a Study with Study.load(path), Study.from_toml(text) or chaintune.load_study(path)")

    @classmethod
    def _make(cls, name: str, path: Optional[str], text: str, folder: str, overrides: Tuple[str, ...]) -> "Study":
        s = object.__new__(cls)
        s._name, s._path, s._text, s._dir, s._overrides = name, path, text, folder, overrides
        s._resolved = _c._resolve(name, text, folder, list(overrides))  # checked now, as the CLI checks
        return s

    @classmethod
    def load(cls, path, overrides=()) -> "Study":
        """Reads and checks a study file (once).

        Parameters
        ----------
        path : str or os.PathLike
            The study file.
        overrides : mapping or sequence of str, optional
            ``{"simulation.horizon": 20.0}``, or ``["simulation.horizon=20.0"]`` as ``--set`` takes.

        Returns
        -------
        Study

        Raises
        ------
        InputError
            The file cannot be read, or the study is refused (the CLI's one-line message).
        """
        path = _path(path)
        # The folder as it is now: a later call from another working directory finds the same files.
        return cls._make(path, path, _c._read(path), os.path.abspath(os.path.dirname(path) or "."),
                         _override_strings(overrides))

    @classmethod
    def from_toml(cls, text: str, base_dir=".", name: str = "<toml>") -> "Study":
        """A study from its TOML text.

        Parameters
        ----------
        text : str
            A study file's content.
        base_dir : str or os.PathLike, optional
            The folder relative paths in it (a CSV target's ``file``) resolve from.
        name : str, optional
            What error messages call it.

        Returns
        -------
        Study
        """
        if not isinstance(text, str):
            raise TypeError("Study.from_toml takes the TOML as a str, got " + type(text).__name__)
        return cls._make(name, None, text, os.path.abspath(_path(base_dir)), ())

    @property
    def path(self) -> Optional[str]:
        return self._path

    @property
    def overrides(self) -> Tuple[str, ...]:
        return self._overrides

    @property
    def resolved_toml(self) -> str:
        """The study with every key filled in (the same as :meth:`to_toml`)."""
        return self._resolved

    def to_toml(self) -> str:
        """The study as a study file with every key filled in (the CLI's ``study.resolved.toml``):
        loading it gives the same study, and the same runs."""
        return self._resolved

    def save(self, path) -> None:
        """Writes :meth:`to_toml` to ``path``; ``chaintune simulate PATH`` then runs this study."""
        with open(_path(path), "w", encoding="utf-8") as f:
            f.write(self._resolved)

    def with_overrides(self, overrides) -> "Study":
        """A new study with these keys set.

        Parameters
        ----------
        overrides : mapping of str to value, or sequence of str
            Key paths to Python values: ``{"simulation.horizon": 20.0, "target.c": [1.5, 0.0]}``.
            An element of an array is ``"target.omega[1]"`` (0-based), a gain's entry also
            ``"controller.sub2.l1"``; setting a ``type`` to another drops the old type's keys.

        Returns
        -------
        Study
        """
        return Study._make(self._name, self._path, self._text, self._dir, self._overrides + _override_strings(overrides))

    @property
    def gains(self) -> Dict[str, float]:
        return dict(_c._gains(self._name, self._text, self._dir, list(self._overrides)))

    def with_gains(self, gains: Mapping[str, float]) -> "Study":
        """A new study with these gains, named as :attr:`gains` names them
        (``{"sub2.l1": 2.0, "k": -0.25}``); writing ``k`` replaces ``p``, ``q``.

        Returns
        -------
        Study
        """
        known = self.gains
        for name in gains:
            if name not in known:
                e = InputError("with_gains: " + str(name) + ": expected a gain of the study (" + ", ".join(known) +
                               "), got unknown gain")
                e.file, e.key, e.line = "with_gains", str(name), 0
                raise e
        return self.with_overrides({"controller." + name: float(value) for name, value in gains.items()})

    def _request(self):
        return self._name, self._text, self._dir, list(self._overrides)

    def __repr__(self):
        try:
            where = self._path if self._path is not None else self._name
            n = len(self._overrides)
        except AttributeError:
            return "<chaintune.Study (not made)>"
        return "<chaintune.Study " + where + ("" if n == 0 else " with %d override%s" % (n, "" if n == 1 else "s")) + ">"

    def __eq__(self, other):
        return isinstance(other, Study) and self._resolved == other._resolved

    def __hash__(self):
        return hash(self._resolved)


def load_study(path, overrides=()) -> Study:
    """Reads and checks a study file: :meth:`Study.load`.

    Parameters
    ----------
    path : str or os.PathLike
        The study file.
    overrides : mapping or sequence of str, optional
        ``{"simulation.horizon": 20.0}``, or ``"key.path=value"`` strings as ``--set`` takes them
        (:func:`gains_of` gives those of ``--gains-from``).

    Returns
    -------
    Study
    """
    return Study.load(path, overrides)


def _study(study) -> Study:
    if isinstance(study, Study):
        return study
    if isinstance(study, (str, os.PathLike)):
        return Study.load(study)
    raise TypeError("a study must be a chaintune.Study, a str or an os.PathLike, got " + type(study).__name__)


def _args(study):
    return _study(study)._request()


def _int(value, name, what="threads"):
    """An optional int argument, checked here so that a wrong type names the public call."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Integral)):
        raise TypeError(name + ": " + what + " must be an int or None, got " + type(value).__name__)
    return None if value is None else int(value)


def _real(value, name, what):
    if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
        raise TypeError(name + ": " + what + " must be a number or None, got " + type(value).__name__)
    return None if value is None else float(value)


class _Bar:
    """progress=True: a tqdm bar (tqdm.auto: a widget in a notebook, text in a terminal) that
    follows the run's fraction and ends at 100% when the call returns."""

    def __init__(self, label: str):
        from tqdm.auto import tqdm  # Debian's python3-tqdm
        self._bar = tqdm(total=1000, desc=label, bar_format="{desc}: {percentage:3.0f}%|{bar}|{postfix}")

    def __call__(self, label, what, fraction):
        self._bar.set_description_str(label, refresh=False)
        self._bar.n = min(1000, max(0, int(round(1000 * fraction))))  # a stage's own fraction (verify's stages)
        self._bar.set_postfix_str(what, refresh=False)
        self._bar.refresh()

    def close(self, finished: bool):
        if finished:
            self._bar.n = 1000
            self._bar.refresh()
        self._bar.close()


def _with_progress(progress, call, label: str):
    """Runs call(callback): progress is None, True (a tqdm bar) or a callable
    (label, what, fraction)."""
    if progress is None or progress is False:
        return call(None)
    if progress is True:
        bar = _Bar(label)
        finished = False
        try:
            out = call(bar)
            finished = True
            return out
        finally:
            bar.close(finished)
    if not callable(progress):
        raise TypeError("progress must be None, True (a progress bar) or a callable (label, what, fraction)")
    return call(progress)


def _inline_table(key: str, mapping: Mapping) -> str:
    """A mapping as a TOML inline table, its keys quoted (a key path stays one key)."""
    items = []
    for k, v in mapping.items():
        if not isinstance(k, str):
            raise TypeError(key + ": keys must be str, got " + type(k).__name__)
        items.append(json.dumps(k, ensure_ascii=False) + " = " + _toml_value(key + "." + k, v))
    return "{ " + ", ".join(items) + " }"


def simulate(study, progress: Progress = None) -> SimulateResult:
    """One closed-loop run (``chaintune simulate``).

    Parameters
    ----------
    study : Study, str or os.PathLike
        The study (a path is loaded as :meth:`Study.load` loads it).
    progress : bool or callable, optional
        True shows a progress bar (tqdm); a callable is called as ``progress(label, what,
        fraction)`` with fraction in [0, 1].

    Returns
    -------
    SimulateResult
    """
    request = _args(study)
    summary, trajectory = _with_progress(progress, lambda cb: _c._simulate(*request, cb), "simulate")
    return SimulateResult(summary, trajectory)


def verify(study, threads: Optional[int] = None, progress: Progress = None) -> Verification:
    """Theorem 5's conditions, a priori and on simulated runs (``chaintune verify``).

    Parameters
    ----------
    study : Study, str or os.PathLike
        The study; its ``[verify]`` section sets the runs.
    threads : int, optional
        Worker threads (0 or None: every core); the result does not depend on it.
    progress : bool or callable, optional
        True shows a progress bar; a callable is called as ``progress(label, what, fraction)``.

    Returns
    -------
    Verification
    """
    request, threads = _args(study), _int(threads, "chaintune.verify")
    summary, checks, deciding = _with_progress(progress, lambda cb: _c._verify(*request, threads, cb), "verify")
    return Verification(summary, checks, deciding)


def tune(study, free: Optional[Mapping] = None, sampled=None, seed: Optional[int] = None,
         threads: Optional[int] = None, max_time: Optional[float] = None, progress: Progress = None) -> TuneResult:
    """The gain search of the study's ``[tune]`` section (``chaintune tune``).

    Parameters
    ----------
    study : Study, str or os.PathLike
        A study with finite ``actuator.tau_max`` (and a ``[tune]`` section, or ``free``).
    free : mapping of str to (float, float), optional
        The free gains and their search bounds, replacing ``[tune.free]``:
        ``{"sub2.l1": (0.2, 20.0), "k": (-0.32, -0.05)}`` (names as :attr:`Study.gains`).
    sampled : int or mapping, optional
        Sampled scenarios of the robust search: their number (``tune.sampled.samples``), or the
        whole ``[tune.sampled]`` table as a mapping (``{"samples": 64, "risk_level": 0.9}``).
    seed : int, optional
        The search's seed (default: ``tune.seed``).
    threads : int, optional
        Worker threads (0: every core); the result does not depend on it.
    max_time : float, optional
        A wall-time limit in s; the best design so far is kept.
    progress : bool or callable, optional
        True shows a progress bar; a callable is called as ``progress(label, what, fraction)``.

    Returns
    -------
    TuneResult
    """
    s = _study(study)
    extra = []
    if free is not None:
        if not isinstance(free, Mapping) or not free:
            raise TypeError("chaintune.tune: free must be a non-empty mapping {gain: (lo, hi)}")
        extra.append("tune.free=" + _inline_table("tune.free", {k: list(v) for k, v in free.items()}))
    if sampled is not None:
        if isinstance(sampled, Mapping):
            extra.append("tune.sampled=" + _inline_table("tune.sampled", sampled))
        elif isinstance(sampled, numbers.Integral) and not isinstance(sampled, bool):
            extra.append("tune.sampled.samples=" + str(int(sampled)))
        else:
            raise TypeError("chaintune.tune: sampled must be an int or a mapping of [tune.sampled] keys")
    if extra:
        s = s.with_overrides(extra)
    request, threads = s._request(), _int(threads, "chaintune.tune")
    seed, max_time = _int(seed, "chaintune.tune", "seed"), _real(max_time, "chaintune.tune", "max_time")
    summary, history, tuned = _with_progress(progress, lambda cb: _c._tune(*request, seed, threads, max_time, cb), "tune")
    return TuneResult(summary, history, Study._make(s._name + " (tuned)", None, tuned, s._dir, ()))


def montecarlo(study, samples: Optional[int] = None, vary: Optional[Mapping] = None, seed: Optional[int] = None,
               threads: Optional[int] = None, verify: Optional[bool] = None,
               progress: Progress = None) -> MonteCarloResult:
    """The study's Monte Carlo class (``chaintune montecarlo``), without an output folder.

    Parameters
    ----------
    study : Study, str or os.PathLike
        A study with a ``[montecarlo]`` section, or any study with ``vary``.
    samples : int, optional
        Samples to run (default: ``montecarlo.samples``).
    vary : mapping of str to mapping, optional
        The class, replacing ``[montecarlo.vary]``: study key paths to distributions,
        ``{"initial.e1": {"dist": "uniform", "lo": 2.0, "hi": 3.0}, "target.omega[1]": {...}}``.
    seed : int, optional
        The sample streams' seed (default: ``montecarlo.seed``).
    threads : int, optional
        Worker threads (0: every core); the samples do not depend on it.
    verify : bool, optional
        False skips the verification of the nominal study (as ``--no-verify``); None: the
        study's ``montecarlo.verify``.
    progress : bool or callable, optional
        True shows a progress bar; a callable is called as ``progress(label, what, fraction)``.

    Returns
    -------
    MonteCarloResult
    """
    if verify is not None and not isinstance(verify, bool):
        raise TypeError("chaintune.montecarlo: verify must be True, False or None")
    s = _study(study)
    if vary is not None:
        if not isinstance(vary, Mapping) or not all(isinstance(d, Mapping) for d in vary.values()):
            raise TypeError("chaintune.montecarlo: vary must be a mapping {key path: {\"dist\": ..., ...}}")
        s = s.with_overrides(["montecarlo.vary=" + _inline_table("montecarlo.vary", vary)])
    request, threads = s._request(), _int(threads, "chaintune.montecarlo")
    samples, seed = _int(samples, "chaintune.montecarlo", "samples"), _int(seed, "chaintune.montecarlo", "seed")
    summary, rows, worst, run = _with_progress(
        progress, lambda cb: _c._montecarlo(*request, samples, seed, threads, verify, cb), "montecarlo")
    studies = [Study._make(s._name + " (worst %d)" % (k + 1), None, text, s._dir, ()) for k, text in enumerate(worst)]
    return MonteCarloResult(summary, rows, studies, run)


def sweep(study, axis: Optional[Mapping] = None, overrides=(), threads: Optional[int] = None,
          progress: Progress = None) -> "Sweep":
    """Runs of one study at several values of one key (``chaintune sweep``).

    Parameters
    ----------
    study : Study, str or os.PathLike
        A study, with ``axis``; or, without it, a sweep file (``[sweep]``).
    axis : mapping of one str to a sequence, optional
        The key and its values, ``{"sub2.l1": [0.5, 1.0, 2.0]}``: any study key, an element
        (``"target.omega[1]"``) or a gain as :attr:`Study.gains` names it.
    overrides : mapping or sequence of str, optional
        Overrides of every run, as ``--set`` takes them (with ``axis``: of the study, before the
        axis value).
    threads : int, optional
        Worker threads (0: every core); the runs do not depend on it.
    progress : bool or callable, optional
        True shows a progress bar; a callable is called as ``progress(label, what, fraction)``.

    Returns
    -------
    Sweep
    """
    threads = _int(threads, "chaintune.sweep")
    if axis is not None and not isinstance(axis, Mapping):  # sweep(file, overrides), as before 0.2
        axis, overrides = None, axis
    if axis is None:
        path, sets = _path(study), list(_override_strings(overrides))
        summary, runs = _with_progress(progress, lambda cb: _c._sweep(path, sets, threads, cb), "sweep")
        return Sweep(summary, runs)
    s = _study(study).with_overrides(overrides)
    if not isinstance(axis, Mapping) or len(axis) != 1:
        raise TypeError("chaintune.sweep: axis must be a mapping of one key to its values, {\"sub2.l1\": [0.5, 1, 2]}")
    (key, values), = axis.items()
    if key in s.gains:
        key = "controller." + key
    import tempfile
    with tempfile.TemporaryDirectory(prefix="chaintune-sweep-") as folder:
        s.save(os.path.join(folder, "study.toml"))
        with open(os.path.join(folder, "sweep.toml"), "w", encoding="utf-8") as f:
            f.write("[sweep]\nstudy = \"study.toml\"\ntitle = " + json.dumps(str(s)) + "\n[sweep.axis]\nkey = " +
                    json.dumps(key) + "\nvalues = " + _toml_value("axis", list(values)) + "\n")
        path = os.path.join(folder, "sweep.toml")
        try:
            summary, runs = _with_progress(progress, lambda cb: _c._sweep(path, [], threads, cb), "sweep")
        except InputError as e:  # named as the caller wrote it, not as the temporary files are
            raise _relocated(e, {path: "chaintune.sweep(axis)", os.path.join(folder, "study.toml"): s._name,
                                 folder: "chaintune.sweep"}) from None
    # The summary names the caller's study, not the temporary files it ran from.
    summary["sweep"], summary["study"] = "chaintune.sweep(axis)", s._name
    return Sweep(summary, runs)


def _relocated(e: InputError, names: Mapping[str, str]) -> InputError:
    """The error `e` with the files of `names` (with their line numbers, which only those files
    have) called by the names given."""
    import re
    message, file = str(e), e.file
    for temp, name in names.items():
        message = re.sub(re.escape(temp) + r"(:\d+)?", lambda _: name, message)
        if file == temp:
            file = name
    out = InputError(message)
    out.file, out.key, out.line = file, e.key, 0 if file != e.file else e.line
    return out
