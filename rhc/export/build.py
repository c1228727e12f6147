"""Compile an exported controller (``rhc.export.codegen``) into a shared library with the system compiler.

The flags keep the arithmetic the one written (no fused multiply-add contraction, no fast-math) so that the C
step rounds as the Python step does to the last few bits; the library needs libc and libm only.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

COMPILERS = ("cc", "gcc", "clang")
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math", "-Wall")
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
        If no compiler is found or the compilation fails (its output in the message).
    """
    directory = Path(directory)
    compiler = compiler or find_compiler()
    if compiler is None:
        raise RuntimeError(f"no C compiler found (set CC or install one of {', '.join(COMPILERS)})")
    sources = sorted(str(p) for p in (directory / "src").glob("*.c"))
    sources += sorted(str(p) for p in directory.glob("*.c"))
    includes = [f"-I{directory / 'inc' / 'public'}", f"-I{directory / 'inc' / 'private'}", f"-I{directory}"]
    out = directory / LIBRARY
    cmd = [compiler, *FLAGS, *includes, *sources, "-o", str(out), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"compilation failed ({' '.join(cmd)}):\n{res.stderr}")
    return out
