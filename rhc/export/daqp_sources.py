"""DAQP's C sources for the heading-limited export: those of the installed daqp's own version (its sdist, MIT).

The C step must solve as the Python backend does, so the sources are those of the very version installed:
``RRS_DAQP_SOURCES`` (a folder with ``src/`` and ``include/``, e.g. an unpacked sdist's ``csrc``), else a cache
under ``~/.cache/rudder-rhc`` filled once by ``pip download daqp==<version> --no-binary :all: --no-deps``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tarfile
import tempfile
from importlib import metadata
from pathlib import Path

ENV = "RRS_DAQP_SOURCES"
CACHE = Path.home() / ".cache" / "rudder-rhc"
# The flags of daqp's own setup.py, with which the installed extension was compiled; PROFILING (its timer) off,
# since the C step has no time budget.
DAQP_FLAGS = ("-O3", "-fassociative-math", "-fno-signed-zeros", "-fno-trapping-math")


def daqp_sources() -> Path:
    """A folder with DAQP's ``src/`` and ``include/`` for the installed daqp version (module docstring).

    Returns
    -------
    Path

    Raises
    ------
    RuntimeError
        If ``RRS_DAQP_SOURCES`` names no such folder, or the sdist cannot be downloaded (pip's message in it).
    """
    given = os.environ.get(ENV)
    if given:
        path = Path(given)
        if not ((path / "src").is_dir() and (path / "include").is_dir()):
            raise RuntimeError(f"{ENV}={given} has no src/ and include/ (give an unpacked daqp sdist's csrc)")
        return path
    version = metadata.version("daqp")
    target = CACHE / f"daqp-{version}"
    csrc = target / f"daqp-{version}" / "csrc"
    if (csrc / "src").is_dir():
        return csrc
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "pip", "download", f"daqp=={version}", "--no-binary", ":all:", "--no-deps", "-q",
               "-d", tmp]
        res = subprocess.run(cmd, capture_output=True, text=True)
        archives = list(Path(tmp).glob("daqp-*.tar.gz"))
        if res.returncode != 0 or not archives:
            raise RuntimeError(f"could not download daqp {version}'s sdist (set {ENV}):\n{res.stderr}")
        target.mkdir(parents=True, exist_ok=True)
        with tarfile.open(archives[0]) as tar:
            tar.extractall(target, filter="data")
    if not (csrc / "src").is_dir():
        raise RuntimeError(f"daqp {version}'s sdist has no csrc/src (set {ENV})")
    return csrc
