#!/usr/bin/env bash
# Installs the Debian 12 packages chaintune builds with (see README, "Dependencies").
# Does nothing when they are all present already.
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config
          libeigen3-dev libboost-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          librandom123-dev libceres-dev libnlopt-cxx-dev libtbb-dev
          libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox libhwy-dev
          chromium libopenmpi-dev openmpi-bin
          pybind11-dev python3-dev python3-numpy python3-pytest python3-pandas python3-matplotlib
          python3-nbclient python3-nbformat python3-ipykernel jupyter-nbconvert
          python3-venv python3-setuptools python3-wheel python3-tqdm)
# chromium: the report test opens report.html in a real (headless) browser;
# libhwy-dev: Google Highway, the vector maths of the lanes engine (runtime dispatch);
# OpenMPI: the multi-process mode of montecarlo (mpirun -np R chaintune montecarlo ...);
# pybind11 and python3-*: the Python package (python/) and its tests, the example notebook run
# headless (nbclient, ipykernel) and its figures (matplotlib); pandas takes the tables as they are;
# venv, setuptools and wheel: `pip install .` into a virtual environment, offline (setuptools 66 builds the
# wheel with the wheel package), tested; tqdm: progress bars.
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
