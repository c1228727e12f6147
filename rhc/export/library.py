"""A ctypes binding of a compiled exported controller (``rhc.export.build``), for testing it against Python.

``CController`` drives the C step as ``RHCController`` is driven (``step(y, u_prev=None, psi_ref=None)``,
``reset``, the counters and telemetry); ``CFilter`` the C filter alone; ``CController.qp_solve`` one QP on the
library's solver workspace. The library's solver workspace is static: load one controller per library file
(a second ``CController`` on the same file would share its solver).
"""

from __future__ import annotations

import ctypes
import time
from pathlib import Path

import numpy as np

from rhc.controller import RHCController
from rhc.export.description import StepDescription
from rhc.interface import Telemetry

_D = ctypes.POINTER(ctypes.c_double)
_L = ctypes.POINTER(ctypes.c_long)
REJECTION_KINDS = ("nonfinite", "out_of_range", "gated", "reinitialised")
# rrs_qp.h's outcomes.
QP_OUTCOMES = {1: "solved", 0: "not solved", 2: "budget exceeded", 3: "error"}


def _filter_struct(desc: StepDescription) -> type[ctypes.Structure]:
    n, p = desc.n, desc.p
    fields = [("x", ctypes.c_double * n), ("P", ctypes.c_double * (n * n)), ("u_pending", ctypes.c_double),
              ("has_pending", ctypes.c_int), ("stationary", ctypes.c_int), ("rejections", ctypes.c_long * 4),
              ("skipped_updates", ctypes.c_long), ("partial_updates", ctypes.c_long),
              ("last_rejected", ctypes.c_int * p), ("any_rejected", ctypes.c_int), ("rejected_run", ctypes.c_long * p),
              ("since_reset", ctypes.c_long), ("nu_var", ctypes.c_double * p)]
    return type("rrs_filter", (ctypes.Structure,), {"_fields_": fields})


def _controller_struct(desc: StepDescription, filt: type[ctypes.Structure]) -> type[ctypes.Structure]:
    m, nvar = desc.A_con.shape[0], desc.nvar
    fields = [("kf", filt), ("u_prev", ctypes.c_double), ("psi_ref", ctypes.c_double),
              ("plan", ctypes.c_double * desc.N), ("slack", ctypes.c_double * (nvar - desc.N + 1)),
              ("lower", ctypes.c_double * m), ("upper", ctypes.c_double * m), ("q", ctypes.c_double * nvar),
              ("warm", ctypes.c_double * nvar), ("last_heading_slack", ctypes.c_double),
              ("fallback_count", ctypes.c_long), ("faults", ctypes.c_long * len(desc.fault_kinds)),
              ("steps", ctypes.c_long), ("last_status", ctypes.c_long), ("last_iterations", ctypes.c_long),
              ("last_used_fallback", ctypes.c_int)]
    return type("rrs_controller", (ctypes.Structure,), {"_fields_": fields})


def _vec(values, size: int, name: str) -> ctypes.Array:
    arr = np.ascontiguousarray(values, dtype=float).ravel()
    if arr.size != size:
        raise ValueError(f"{name} must have {size} entries, got {arr.size}")
    return (ctypes.c_double * size)(*arr.tolist())


class _Library:
    """The compiled library with its functions' signatures."""

    def __init__(self, path: str | Path, desc: StepDescription) -> None:
        self.path = Path(path)
        self.lib = ctypes.CDLL(str(self.path.resolve()))
        self.desc = desc
        self.filter_type = _filter_struct(desc)
        self.controller_type = _controller_struct(desc, self.filter_type)
        lib = self.lib
        for name, size in (("rrs_sizeof_filter", self.filter_type), ("rrs_sizeof_controller", self.controller_type)):
            getattr(lib, name).restype = ctypes.c_long
            if getattr(lib, name)() != ctypes.sizeof(size):
                raise RuntimeError(f"{self.path}: {name} disagrees with the binding's layout")
        F, C = ctypes.POINTER(self.filter_type), ctypes.POINTER(self.controller_type)
        for name, args, res in (
                ("rrs_filter_reset", [F, _D], None), ("rrs_filter_update", [F, _D], ctypes.c_int),
                ("rrs_filter_predict", [F, ctypes.c_double], None), ("rrs_filter_state", [F, _D], None),
                ("rrs_reset", [C, _D], None), ("rrs_step", [C, _D, _D, _D, _D], ctypes.c_int),
                ("rrs_warm_start", [C, _D, _D, ctypes.c_long], ctypes.c_int),
                ("rrs_fault_counts", [C, _L], None),
                ("rrs_project", [ctypes.c_double, ctypes.c_double], ctypes.c_double),
                ("rrs_qp_solve", [_D, _D, _D, _D, _D, _L, _L], ctypes.c_int), ("rrs_qp_reset", [], None)):
            fn = getattr(lib, name)
            fn.argtypes, fn.restype = args, res


class CFilter:
    """The C filter (``rrs_filter_*``) with ``AugmentedKalmanFilter``'s ``update``, ``predict``, ``x`` and
    counters.

    Parameters
    ----------
    library : str or Path
        The compiled library.
    desc : StepDescription
        The description it was exported from.
    """

    def __init__(self, library: str | Path, desc: StepDescription) -> None:
        self._lib = _Library(library, desc)
        self._f = self._lib.filter_type()
        self.reset()

    def reset(self, x0=None) -> None:
        """Restart from ``x0`` (default zero) with the stationary prior covariance."""
        arg = None if x0 is None else _vec(x0, self._lib.desc.n, "x0")
        self._lib.lib.rrs_filter_reset(ctypes.byref(self._f), arg)

    def update(self, y) -> None:
        """Measurement update with ``y`` (``None``: no measurement), slides eq. (18) [DeDona2004]."""
        arg = None if y is None else _vec(y, self._lib.desc.p, "y")
        if self._lib.lib.rrs_filter_update(ctypes.byref(self._f), arg) != 0:
            raise np.linalg.LinAlgError("singular innovation covariance")

    def predict(self, u: float) -> None:
        """Time update with the applied input ``u``, slides eq. (17) [DeDona2004]."""
        self._lib.lib.rrs_filter_predict(ctypes.byref(self._f), float(u))

    @property
    def x(self) -> np.ndarray:
        """The estimate (a deferred prediction applied, as ``AugmentedKalmanFilter.x``)."""
        out = (ctypes.c_double * self._lib.desc.n)()
        self._lib.lib.rrs_filter_state(ctypes.byref(self._f), out)
        return np.array(out[:])

    @property
    def P(self) -> np.ndarray:
        """The covariance, shape (n, n)."""
        n = self._lib.desc.n
        return np.array(self._f.P[:]).reshape(n, n)

    @property
    def rejections(self) -> dict[str, int]:
        """Rejections by kind (``REJECTION_KINDS``)."""
        return dict(zip(REJECTION_KINDS, self._f.rejections[:], strict=True))

    @property
    def skipped_updates(self) -> int:
        return int(self._f.skipped_updates)

    @property
    def partial_updates(self) -> int:
        return int(self._f.partial_updates)


class CController:
    """The C step (``rrs_step``) driven as ``RHCController`` is.

    Parameters
    ----------
    library : str or Path
        The compiled library (one ``CController`` per library file: its solver workspace is static).
    desc : StepDescription
        The description it was exported from.
    """

    def __init__(self, library: str | Path, desc: StepDescription) -> None:
        self._lib = _Library(library, desc)
        self.desc = desc
        self._c = self._lib.controller_type()
        self._step_time = 0.0
        self.reset()

    def hand_over(self, ctrl: RHCController) -> None:
        """Start from ``ctrl``'s present state: its filter (estimate, covariance, deferred prediction, screening
        state and counters), previous command, heading reference, plan and counters; the solver fresh.

        For the hand-over from the open loop (``ctrl`` reset and its filter run over the record, as
        ``rhc.studies.experiment.Realisation`` starts its controller).

        Raises
        ------
        ValueError
            If ``ctrl`` has stepped since its reset (its solver's adapted state cannot be carried over) or was
            built with other constants than this library's.
        """
        if ctrl.steps != 0:
            raise ValueError("hand over a controller that has not stepped since its reset (its solver's state "
                             "cannot be carried over)")
        if not np.array_equal(ctrl._FO, self.desc.FO) or not np.array_equal(ctrl.kalman._M_ss, self.desc.M_ss):
            raise ValueError("the controller's constants are not this library's")
        self.reset()
        kf, f, c = ctrl.kalman, self._c.kf, self._c
        p = self.desc.p
        f.x[:] = kf._kf.x[:, 0].tolist()
        f.P[:] = np.asarray(kf._kf.P, dtype=float).ravel().tolist()
        f.has_pending, f.u_pending = kf._u_pending is not None, kf._u_pending or 0.0
        f.stationary = bool(kf.stationary)
        f.rejections[:] = [kf.rejections[k] for k in REJECTION_KINDS]
        f.skipped_updates, f.partial_updates = kf.skipped_updates, kf.partial_updates
        f.last_rejected[:] = [int(v) for v in kf.last_rejected[:p]]
        f.any_rejected = bool(kf._any_rejected)
        f.rejected_run[:] = [int(v) for v in kf._rejected_run[:p]]
        f.since_reset = kf._since_reset
        f.nu_var[:] = list(kf._nu_var)
        c.u_prev, c.psi_ref = ctrl.u_prev, ctrl.psi_ref
        c.plan[:] = ctrl._plan.tolist()
        c.slack[:ctrl._slack.size] = ctrl._slack.tolist()
        c.fallback_count = ctrl.fallback_count
        c.faults[:] = [ctrl._faults[k] for k in self.desc.fault_kinds]
        c.last_heading_slack = ctrl.last_heading_slack

    def reset(self, x0=None) -> None:
        """Restart as ``RHCController.reset``: filter at ``x0``, fresh solver workspace, counters cleared."""
        arg = None if x0 is None else _vec(x0, self.desc.n, "x0")
        self._lib.lib.rrs_reset(ctypes.byref(self._c), arg)

    def warm_start(self, y, u) -> None:
        """Start where an open-loop record ends, as ``RHCController.warm_start`` (``rrs_warm_start``): reset,
        the filter run over the record ``y`` (n, 4) with the commands ``u`` (n,) and kept as it leaves it,
        counters cleared, the previous command the record's last clipped to ``+-u_max``.

        Raises
        ------
        ValueError
            If the record is empty, the shapes disagree or a command is not finite (nothing changed).
        """
        y = np.ascontiguousarray(y, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        if u.ndim != 1 or y.shape != (u.size, self.desc.p):
            raise ValueError(f"y must be (n, {self.desc.p}) and u (n,), got {y.shape} and {u.shape}")
        if self._lib.lib.rrs_warm_start(ctypes.byref(self._c), _vec(y, y.size, "y"), _vec(u, u.size, "u"),
                                        u.size) != 0:
            raise ValueError("the record must have a row at least and finite commands u (rad)")

    def step(self, y, u_prev: float | None = None, psi_ref: float | None = None) -> float:
        """One control period (``RHCController.step`` without preview): the rudder command (rad).

        Raises
        ------
        ValueError
            If ``psi_ref`` is not finite (the C step refuses it, as the Python step does).
        """
        ya = None if y is None else _vec(y, self.desc.p, "y")
        up = None if u_prev is None else ctypes.byref(ctypes.c_double(float(u_prev)))
        pr = None if psi_ref is None else ctypes.byref(ctypes.c_double(float(psi_ref)))
        out = ctypes.c_double()
        t0 = time.perf_counter()
        code = self._lib.lib.rrs_step(ctypes.byref(self._c), ya, up, pr, ctypes.byref(out))
        self._step_time = time.perf_counter() - t0
        if code != 0:
            raise ValueError(f"psi_ref must be a finite heading in rad, got {psi_ref}")
        return out.value

    @property
    def telemetry(self) -> Telemetry:
        """What the last step did (``rhc.interface.Telemetry``); ``solve_time`` is the wall time of the whole C
        step as seen from here (the C library keeps no clock)."""
        status = "solved" if not self.last_used_fallback else f"{self.desc.solver} status {self.last_status}"
        if self.steps == 0:
            status = "not run"
        return Telemetry(status, self.last_iterations, self._step_time, self.last_used_fallback,
                         self.fallback_count, self.fault_counts)

    def qp_solve(self, q, lower, upper, warm) -> tuple[np.ndarray, str, int, int]:
        """One QP (16) of the slides [DeDona2004] on the library's solver: ``(x, outcome, status, iterations)``."""
        nvar, m = self.desc.nvar, self.desc.A_con.shape[0]
        x = (ctypes.c_double * nvar)()
        status, iters = ctypes.c_long(), ctypes.c_long()
        outcome = self._lib.lib.rrs_qp_solve(_vec(q, nvar, "q"), _vec(lower, m, "lower"), _vec(upper, m, "upper"),
                                             _vec(warm, nvar, "warm"), x, ctypes.byref(status), ctypes.byref(iters))
        return np.array(x[:]), QP_OUTCOMES[outcome], status.value, iters.value

    def qp_reset(self) -> None:
        """The solver workspace as a fresh setup leaves it."""
        self._lib.lib.rrs_qp_reset()

    def project(self, u: float, u_prev: float) -> float:
        """``rrs_project``: the closest command to ``u`` within both rudder bounds of ``u_prev``."""
        return self._lib.lib.rrs_project(float(u), float(u_prev))

    @property
    def fault_counts(self) -> dict[str, int]:
        """Faults since the last reset, by kind (``rhc.controller.FAULT_KINDS``)."""
        out = (ctypes.c_long * len(self.desc.fault_kinds))()
        self._lib.lib.rrs_fault_counts(ctypes.byref(self._c), out)
        return dict(zip(self.desc.fault_kinds, out[:], strict=True))

    @property
    def x(self) -> np.ndarray:
        """The filter's estimate."""
        out = (ctypes.c_double * self.desc.n)()
        self._lib.lib.rrs_filter_state(ctypes.byref(self._c.kf), out)
        return np.array(out[:])

    @property
    def predicted_inputs(self) -> np.ndarray:
        """The plan of the last step (rad)."""
        return np.array(self._c.plan[:])

    @property
    def u_prev(self) -> float:
        return float(self._c.u_prev)

    @property
    def fallback_count(self) -> int:
        return int(self._c.fallback_count)

    @property
    def last_used_fallback(self) -> bool:
        return bool(self._c.last_used_fallback)

    @property
    def last_iterations(self) -> int:
        return int(self._c.last_iterations)

    @property
    def last_status(self) -> int:
        """The solver's own status code of the last step (OSQP's ``status_val``; negative: its error code)."""
        return int(self._c.last_status)

    @property
    def last_heading_slack(self) -> float:
        return float(self._c.last_heading_slack)

    @property
    def steps(self) -> int:
        return int(self._c.steps)

