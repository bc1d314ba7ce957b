#!/usr/bin/env bash
# The main job. Without arguments: the flagship pipeline on the paper scenario
# (studies/flagship/pipeline.toml): verify the paper's gains, tune them, verify the tuned gains,
# Monte Carlo of both, and one report, results/flagship/report.html (about 2 minutes on 2 cores).
# With arguments: `chaintune ARGS...`.
set -euo pipefail
cd "$(dirname "$0")"
scripts/build.sh >&2
if [ $# -eq 0 ]; then
  exec build/apps/chaintune pipeline studies/flagship/pipeline.toml --out results/flagship --force
fi
exec build/apps/chaintune "$@"
