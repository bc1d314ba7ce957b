"""`pip install .` into a fresh virtual environment, offline, and the installed package used
from another folder: what a user does after the README's two commands."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from documents import as_file

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("CHAINTUNE_CLI", str(ROOT / "build" / "apps" / "chaintune"))


def test_pip_install_into_a_fresh_venv_and_import_from_elsewhere(tmp_path):
    env_dir = tmp_path / "env"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(env_dir)], check=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # nothing of the build tree
    pip = subprocess.run([str(env_dir / "bin" / "pip"), "install", "--no-build-isolation", "--no-index", "-q", str(ROOT)],
                         capture_output=True, text=True, env=env)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()
    probe = (
        "import json, chaintune, pathlib\n"
        "s = chaintune.load_study(" + repr(str(ROOT / "studies" / "paper" / "study.toml")) + ")\n"
        "r = chaintune.simulate(s)\n"
        "p = pathlib.Path(chaintune.__file__).parent\n"
        "print(json.dumps({'version': chaintune.__version__, 'file': chaintune.__file__,\n"
        "                  'typed': (p / 'py.typed').exists(), 'stub': (p / '__init__.pyi').exists(),\n"
        "                  'summary': r.summary}))\n")
    out = subprocess.run([str(env_dir / "bin" / "python"), "-c", probe], cwd=work, capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    assert Path(got["file"]).resolve().is_relative_to(env_dir.resolve()), got["file"]
    cmake_version = re.search(r"project\(chaintune VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
    assert got["version"] == cmake_version
    cli = subprocess.run([CLI, "--version"], capture_output=True, text=True, check=True)
    assert cmake_version in cli.stdout
    assert got["typed"] and got["stub"]
    # The run itself, against the CLI's summary of the same study.
    cli_run = subprocess.run([CLI, "simulate", str(ROOT / "studies" / "paper" / "study.toml"), "-q", "--out",
                              str(tmp_path / "cli")], capture_output=True, text=True)
    assert cli_run.returncode == 0, cli_run.stderr
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert as_file(got["summary"]) == summary
