"""Write a built controller as a self-contained C library: its constants, its solver and its step.

``export_c(ctrl, directory)`` writes into ``directory``

- ``rrs_constants.h`` / ``rrs_constants.c``: the ``StepDescription`` (``rhc.export.description``) as C arrays,
  every double printed as the shortest text that reads back to the same bits;
- the solver: OSQP's code generator in its "matrices" mode (embedded mode 2: adaptive rho without allocation;
  the "vectors" mode cannot adapt rho, and with the shipped settings hit the iteration budget on a third of
  the steps) set up exactly as ``RHCController.reset`` sets up its backend, with ``rrs_qp_osqp.c`` on top;
  or, for the DAQP path (the heading limit's default), DAQP's C sources of the installed version
  (``rhc.export.daqp_sources``, MIT, its licence beside them) under ``daqp/`` with ``rrs_qp_daqp.c`` on top;
- the step: ``rrs_controller.c`` and the headers, copied from this package.

The QP is the slides' (16) [DeDona2004]. Nothing here compiles; ``rhc.export.build`` does.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from rhc.backends import make_backend
from rhc.controller import RHCController
from rhc.export.daqp_sources import daqp_sources
from rhc.export.description import StepDescription, describe

SOURCES = Path(__file__).resolve().parent / "c"
# The step's own sources, copied beside the generated ones.
STEP_FILES = ("rrs_controller.c", "rrs_controller.h", "rrs_qp.h")
SOLVER_FILES = {"osqp": ("rrs_qp_osqp.c",), "daqp": ("rrs_qp_daqp.c",)}
# The generated workspace's symbols start with this (rrs_solver).
OSQP_PREFIX = "rrs_"
# OSQP's demo program and its Makefile: a main() of its own, not part of the library.
OSQP_DEMO = ("emosqp.c", "Makefile")
# What each path writes, removed before an export of the other path into the same folder.
OUTPUTS = {"osqp": ("src", "inc", "osqp_configure.h", f"{OSQP_PREFIX}workspace.c", f"{OSQP_PREFIX}workspace.h",
                    "rrs_qp_osqp.c"),
           "daqp": ("daqp", "rrs_qp_daqp.c")}


def export_c(ctrl: RHCController, directory: str | Path) -> StepDescription:
    """Write ``ctrl``'s step as C sources into ``directory`` (module docstring).

    Parameters
    ----------
    ctrl : RHCController
        A built controller, OSQP or DAQP path (``rhc.export.description.describe`` says what is refused).
    directory : str or Path
        Created if missing; an earlier export's files are overwritten (and the other solver's removed).

    Returns
    -------
    StepDescription
        The constants written, which the C step uses.

    Raises
    ------
    ValueError
        If the controller cannot be exported (its solver, a time budget).
    RuntimeError
        If the DAQP path's sources cannot be had (``rhc.export.daqp_sources``).
    """
    desc = describe(ctrl)
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    for solver, names in OUTPUTS.items():
        for name in names if solver != desc.solver else ():
            path = out / name
            if path.is_dir():
                shutil.rmtree(path)
            else:
                path.unlink(missing_ok=True)
    if desc.solver == "osqp":
        _osqp_codegen(ctrl, desc, out)
    else:
        _daqp_copy(out)
    header, source = constants_source(desc)
    (out / "rrs_constants.h").write_text(header)
    (out / "rrs_constants.c").write_text(source)
    for name in STEP_FILES + SOLVER_FILES[desc.solver]:
        shutil.copyfile(SOURCES / name, out / name)
    return desc


def _osqp_codegen(ctrl: RHCController, desc: StepDescription, out: Path) -> None:
    # A fresh backend with the arguments reset() gives its own: the workspace starts where the controller's does.
    backend = make_backend("osqp", desc.H, desc.A_con, desc.lower.copy(), desc.upper.copy(), ctrl.osqp_settings,
                           desc.iteration_budget, None)
    backend._solver.codegen(str(out), parameters="matrices", extension_name=None, prefix=OSQP_PREFIX,
                            force_rewrite=True)
    for name in OSQP_DEMO:
        (out / name).unlink(missing_ok=True)


def _daqp_copy(out: Path) -> None:
    src = daqp_sources()
    for part in ("src", "include"):
        shutil.copytree(src / part, out / "daqp" / part, dirs_exist_ok=True)
    licence = src.parent / "LICENSE"
    if licence.is_file():
        shutil.copyfile(licence, out / "daqp" / "LICENSE")


def _c_double(v: float) -> str:
    v = float(v)
    if math.isnan(v):
        raise ValueError("a constant of the step is NaN")
    if math.isinf(v):
        return "INFINITY" if v > 0 else "-INFINITY"
    text = repr(v)
    return text if any(c in text for c in ".en") else text + ".0"


def _array(name: str, values) -> tuple[str, str]:
    flat = np.asarray(values, dtype=float).ravel()
    body = ",\n    ".join(", ".join(_c_double(v) for v in flat[i:i + 4]) for i in range(0, flat.size, 4))
    return f"extern const double {name}[{flat.size}];", f"const double {name}[{flat.size}] = {{\n    {body}\n}};"


def constants_source(desc: StepDescription) -> tuple[str, str]:
    """The text of ``rrs_constants.h`` and ``rrs_constants.c`` for ``desc``.

    Parameters
    ----------
    desc : StepDescription
        The step's constants (filter of slides eq. (17)-(18) and QP (16) [DeDona2004]).

    Returns
    -------
    (header, source) : tuple of str
    """
    defines = {
        "RRS_N": desc.N, "RRS_NX": desc.n, "RRS_NY": desc.p, "RRS_NVAR": desc.nvar, "RRS_NCON": desc.A_con.shape[0],
        "RRS_NFO": desc.FO.shape[0], "RRS_NH": desc.nh, "RRS_HEADING_ROW": desc.heading_row,
        "RRS_RATE_ROW": desc.nvar, "RRS_NSLACK": desc.nvar - desc.N, "RRS_I_PSI": desc.i_psi,
        "RRS_NFAULTS": len(desc.fault_kinds), "RRS_REINIT_AFTER": desc.reinit_after,
        "RRS_INNOVATION_MEMORY": desc.innovation_memory, "RRS_FRAME_GATING": int(desc.frame_gating),
        "RRS_ITERATION_BUDGET": desc.iteration_budget, "RRS_COMMAND_DELAY": desc.command_delay,
        "RRS_TS": _c_double(desc.Ts),
        "RRS_U_MAX": _c_double(desc.u_max), "RRS_DU_MAX": _c_double(desc.du_max), "RRS_GATE": _c_double(desc.gate),
        "RRS_REINIT_INFLATION": _c_double(desc.reinit_inflation), "RRS_SLACK_SCALE": _c_double(desc.slack_scale),
    }
    defines.update({f"RRS_FAULT_{kind.upper()}": i for i, kind in enumerate(desc.fault_kinds)})
    arrays = {
        "rrs_FO": desc.FO, "rrs_q_template": desc.q_template, "rrs_lower": desc.lower, "rrs_upper": desc.upper,
        "rrs_A": desc.A, "rrs_B": desc.B, "rrs_C": desc.C, "rrs_Q": desc.Q, "rrs_R": desc.R, "rrs_P_ss": desc.P_ss,
        "rrs_P_post_ss": desc.P_post_ss, "rrs_K_ss": desc.K_ss, "rrs_S_ss_diag": desc.S_ss_diag,
        "rrs_M_ss": desc.M_ss, "rrs_M_pred": desc.M_pred, "rrs_AB": desc.AB, "rrs_initial_state": desc.initial_state,
        "rrs_limits": desc.limits, "rrs_H": desc.H, "rrs_A_con": desc.A_con,
    }
    decls, defs = zip(*(_array(k, v) for k, v in arrays.items()), strict=True)
    names = ", ".join(f'"{k}"' for k in desc.fault_kinds)
    header = "\n".join([
        "/* Constants of one exported RHCController (written by rhc.export.codegen; do not edit). */",
        "#ifndef RRS_CONSTANTS_H", "#define RRS_CONSTANTS_H", "#include <math.h>", "",
        *(f"#define {k} {v}" for k, v in defines.items()), "", *decls,
        "extern const char *const rrs_fault_names[RRS_NFAULTS];", "", "#endif", ""])
    source = "\n".join(['#include "rrs_constants.h"', "", *defs, "",
                        f"const char *const rrs_fault_names[RRS_NFAULTS] = {{{names}}};", ""])
    return header, source
