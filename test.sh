#!/usr/bin/env bash
# Builds chaintune and runs the whole test suite (GoogleTest via CTest).
set -euo pipefail
cd "$(dirname "$0")"
scripts/build.sh >&2
ctest --test-dir build -j2 --output-on-failure "$@"
