"""Compile an exported controller (``rhc.export.codegen``) into a shared library with the system compiler.

The step's and OSQP's sources are compiled with flags that keep the arithmetic the one written (no fused
multiply-add contraction, no fast-math), so that the C step rounds as the Python step does to the last few
bits; DAQP's with the flags of its own setup.py (``rhc.export.daqp_sources.DAQP_FLAGS``), with which the
installed daqp was compiled. The library needs libc and libm only.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from rhc.export.daqp_sources import DAQP_FLAGS

COMPILERS = ("cc", "gcc", "clang")
FLAGS = ("-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-fno-fast-math", "-Wall")
LIBRARY = "librrs_controller.so"


def find_compiler() -> str | None:
    """The C compiler named by ``CC``, else the first of ``COMPILERS`` on the path; None if there is none."""
    for name in ((os.environ.get("CC"),) if os.environ.get("CC") else ()) + COMPILERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def build_shared(directory: str | Path, compiler: str | None = None) -> Path:
    """Compile the exported sources in ``directory`` into ``directory / LIBRARY``.

    Parameters
    ----------
    directory : str or Path
        Where ``export_c`` wrote the sources.
    compiler : str, optional
        The compiler to use; default ``find_compiler()``.

    Returns
    -------
    Path
        The shared library.

    Raises
    ------
    RuntimeError
        If no compiler is found or a compilation fails (its output in the message).
    """
    directory = Path(directory)
    compiler = compiler or find_compiler()
    if compiler is None:
        raise RuntimeError(f"no C compiler found (set CC or install one of {', '.join(COMPILERS)})")
    daqp = directory / "daqp"
    if daqp.is_dir():
        includes = [f"-I{daqp / 'include'}"]
        groups = [(sorted((daqp / "src").glob("*.c")), ("-std=c99", "-fPIC", *DAQP_FLAGS))]
    else:
        includes = [f"-I{directory / 'inc' / 'public'}", f"-I{directory / 'inc' / 'private'}"]
        groups = [(sorted((directory / "src").glob("*.c")), FLAGS)]
    includes.append(f"-I{directory}")
    groups.append((sorted(directory.glob("*.c")), FLAGS))
    objects = []
    for sources, flags in groups:
        for src in sources:
            obj = src.with_suffix(".o")
            _run([compiler, *flags, *includes, "-c", str(src), "-o", str(obj)])
            objects.append(str(obj))
    out = directory / LIBRARY
    _run([compiler, "-shared", *objects, "-o", str(out), "-lm"])
    return out


def _run(cmd: list[str]) -> None:
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"compilation failed ({' '.join(cmd)}):\n{res.stderr}")
