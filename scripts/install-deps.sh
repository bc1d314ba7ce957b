#!/usr/bin/env bash
# Installs the Debian 12 packages chaintune builds with (see README, "Dependencies").
# Does nothing when they are all present already.
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config
          libeigen3-dev libboost-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          librandom123-dev libceres-dev libnlopt-cxx-dev libtbb-dev
          libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox libhwy-dev
          chromium libopenmpi-dev openmpi-bin)
# chromium: the report test opens report.html in a real (headless) browser;
# libhwy-dev: Google Highway, the vector maths of the lanes engine (runtime dispatch);
# OpenMPI: the multi-process mode of montecarlo (mpirun -np R chaintune montecarlo ...).
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "installing: ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
