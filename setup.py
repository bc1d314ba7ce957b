"""Builds the extension `chaintune._chaintune` with the project's CMake build, then packages
python/chaintune with it (pip install . runs this; see pyproject.toml).

The build folder is $CHAINTUNE_BUILD_DIR, or build/ beside this file: the same build the CLI and
the tests use (configured here as scripts/build.sh configures it when it is not yet). Nothing is
downloaded."""

import os
import re
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = Path(__file__).resolve().parent


def version() -> str:
    """The project's version, as CMakeLists.txt states it (the CLI's --version)."""
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(chaintune VERSION ([0-9.]+)", text).group(1)


class BuildWithCMake(build_py):
    """build_py, then the extension from CMake beside the package's sources."""

    def run(self):
        build = Path(os.environ.get("CHAINTUNE_BUILD_DIR", ROOT / "build"))
        if not (build / "CMakeCache.txt").exists():
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja",
                                   "-DCMAKE_BUILD_TYPE=Release"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_chaintune", "--parallel", "2"])
        super().run()
        modules = sorted((build / "python" / "chaintune").glob("_chaintune*.so"))
        if not modules:
            raise RuntimeError("the CMake build made no _chaintune module (is pybind11-dev installed?)")
        package = Path(self.build_lib) / "chaintune"
        package.mkdir(parents=True, exist_ok=True)
        shutil.copy2(modules[0], package / modules[0].name)


class BinaryDistribution(Distribution):
    """The wheel holds a compiled module: tag it for this platform and Python."""

    def has_ext_modules(self):
        return True


# setuptools' own staging (build/lib, the egg-info) goes inside the CMake build, not beside
# the sources.
STAGING = Path(os.environ.get("CHAINTUNE_BUILD_DIR", ROOT / "build")) / "setuptools"
STAGING.mkdir(parents=True, exist_ok=True)

setup(
    version=version(),
    options={"build": {"build_base": str(STAGING)}, "egg_info": {"egg_base": str(STAGING)}},
    packages=["chaintune"],
    package_dir={"": "python"},
    package_data={"chaintune": ["py.typed", "*.pyi"]},
    cmdclass={"build_py": BuildWithCMake},
    distclass=BinaryDistribution,
)
