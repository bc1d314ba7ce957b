#!/usr/bin/env bash
# The main job. Without arguments: the flagship study (the paper's parameters, read
# consistently), written to results/paper/simulate/. With arguments: `chaintune ARGS...`.
set -euo pipefail
cd "$(dirname "$0")"
scripts/build.sh >&2
if [ $# -eq 0 ]; then
  exec build/apps/chaintune simulate studies/paper/study.toml --out results/paper/simulate --force
fi
exec build/apps/chaintune "$@"
