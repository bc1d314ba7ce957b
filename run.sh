#!/usr/bin/env bash
# The main job. Without arguments: the flagship study (the paper's parameters, read
# consistently): one closed-loop run into results/paper/simulate/ (with a figure) and the
# verification report results/paper/verify.md. With arguments: `chaintune ARGS...`.
set -euo pipefail
cd "$(dirname "$0")"
scripts/build.sh >&2
if [ $# -eq 0 ]; then
  build/apps/chaintune simulate studies/paper/study.toml --out results/paper/simulate --force
  scripts/plot-run.sh results/paper/simulate
  echo
  exec build/apps/chaintune verify studies/paper/study.toml --out results/paper --force
fi
exec build/apps/chaintune "$@"
