"""chaintune from Python: the finite-time switching tracking controller's workflows.

    import chaintune, pandas
    study = chaintune.load_study("studies/paper/study.toml")
    run = chaintune.simulate(study)            # run.summary (dict), run.trajectory (columns)
    pandas.DataFrame(run.trajectory).plot(x="t", y=["e1", "e2"])
    mc = chaintune.montecarlo(chaintune.load_study("studies/robustness/study.toml"), samples=200)

Every call runs the same code as the chaintune command of the same name and gives the same
numbers. Tables (trajectories, Monte Carlo samples, sweep runs) are dicts of 1-D NumPy arrays,
one per column, with the CLI's CSV column names; NaN is "not settled". Bad input raises
chaintune.InputError (a ValueError) with the CLI's one-line message and .file, .key, .line.
Ctrl-C stops a run at its next progress check and raises KeyboardInterrupt. `progress` is a
callable (label, what, fraction). See docs/python.md.
"""

import json
import os
from dataclasses import dataclass
from typing import Callable, Dict, Optional, Sequence, Tuple

from ._chaintune import InputError, gains_of
from . import _chaintune as _c

__all__ = ["InputError", "Study", "gains_of", "load_study", "simulate", "verify", "tune", "montecarlo", "sweep",
           "Run", "MonteCarlo", "Sweep"]

Progress = Optional[Callable[[str, str, float], None]]


@dataclass
class Run:
    """One closed-loop run: summary.json as a dict, trajectory.csv as columns."""
    summary: dict
    trajectory: Dict[str, object]


@dataclass
class MonteCarlo:
    """A Monte Carlo study: summary.json as a dict, samples.csv as columns."""
    summary: dict
    samples: Dict[str, object]


@dataclass
class Sweep:
    """A sweep: summary.json as a dict, runs.csv as columns."""
    summary: dict
    runs: Dict[str, object]


@dataclass(frozen=True)
class Study:
    """A study file that loaded, with its overrides: what each call runs (the file is read
    again by each call, as the CLI does). resolved_toml is the study with every default."""
    path: str
    overrides: Tuple[str, ...] = ()
    resolved_toml: str = ""

    def __repr__(self):
        return "<chaintune.Study " + str(getattr(self, "path", "?")) + ">"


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


def _overrides(overrides) -> Tuple[str, ...]:
    if isinstance(overrides, str):
        raise TypeError("overrides must be a sequence of \"key.path=value\" strings, not one string")
    out = tuple(overrides)
    for o in out:
        if not isinstance(o, str):
            raise TypeError("an override must be a \"key.path=value\" string, got " + type(o).__name__)
    return out


def load_study(path, overrides: Sequence[str] = ()) -> Study:
    """Loads and checks a study file; overrides are "key.path=value" strings, as --set takes
    (gains_of(tuned_toml) gives those of --gains-from)."""
    path, overrides = _path(path), _overrides(overrides)
    return Study(path, overrides, _c._load_study(path, list(overrides)))


def _study(study) -> Study:
    return study if isinstance(study, Study) else load_study(study)


def _args(study):
    s = _study(study)
    return _path(s.path), list(_overrides(s.overrides))


def simulate(study, progress: Progress = None) -> Run:
    """chaintune simulate: one closed-loop run."""
    summary, trajectory = _c._simulate(*_args(study), progress)
    return Run(json.loads(summary), trajectory)


def verify(study, progress: Progress = None) -> dict:
    """chaintune verify: Theorem 5's conditions, a priori and on simulated runs (verify.json)."""
    return json.loads(_c._verify(*_args(study), progress))


def tune(study, seed: Optional[int] = None, threads: Optional[int] = None,
         max_time: Optional[float] = None, progress: Progress = None) -> dict:
    """chaintune tune: the gain search of the study's [tune] section (tune.json, with the
    tuned gains under "best" and the certificate)."""
    return json.loads(_c._tune(*_args(study), seed, threads, max_time, progress))


def montecarlo(study, samples: Optional[int] = None, seed: Optional[int] = None,
               threads: Optional[int] = None, progress: Progress = None,
               verify: Optional[bool] = None) -> MonteCarlo:
    """chaintune montecarlo: the study's [montecarlo] class, without an output folder.

    verify=False skips the verification of the nominal study (as --no-verify); its verdict is
    then reported as not run. None: the study's montecarlo.verify (true by default)."""
    if verify is not None and not isinstance(verify, bool):
        raise TypeError("chaintune.montecarlo: verify must be True, False or None")
    summary, rows = _c._montecarlo(*_args(study), samples, seed, threads, verify, progress)
    return MonteCarlo(json.loads(summary), rows)


def sweep(path: str, overrides: Sequence[str] = (), threads: Optional[int] = None,
          progress: Progress = None) -> Sweep:
    """chaintune sweep: the runs of a sweep file."""
    summary, runs = _c._sweep(_path(path), list(_overrides(overrides)), threads, progress)
    return Sweep(json.loads(summary), runs)
