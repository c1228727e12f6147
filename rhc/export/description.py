"""The one description of a built controller's step that the Python step and the exported C share.

``describe`` reads from a built ``RHCController`` every constant its ``step`` uses (the filter's matrices and
stationary gain, its screening limits and gate, the QP's linear-term map, bound templates and heading rows, the
rudder bounds) into a ``StepDescription``; ``rhc.export.codegen`` writes exactly these numbers into C, so that
the C step (``rhc/export/c/rrs_controller.c``) runs the same operations on the same constants in the same order
as ``RHCController.step``. The step is the one of the slides [DeDona2004]: the filter's update (18), the QP (16)
with the rudder bounds, the first move applied and the filter's prediction (17); with ``command_delay`` 1 the
prediction with the committed command comes before the QP, which plans from one period later.

What the C step does not cover is refused here, with the reason: a preview-fusing step (the C step takes no
preview; a controller whose model could take one is exported as its step without preview), a wall-clock budget
(``time_budget``: the C step stops by iteration count only, which keeps it reproducible) and the qpsolvers
backends (for comparisons only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from estimation import augmented_kf
from rhc.controller import FAULT_KINDS, HEADING_SLACK_SCALE, RHCController

# The solvers the C step can embed: OSQP through its code generator, DAQP from its C sources.
EXPORTABLE_SOLVERS = ("osqp", "daqp")


@dataclass(frozen=True)
class StepDescription:
    """The constants of ``RHCController.step`` for one built controller (SI units, radians).

    Attributes
    ----------
    solver : str
        ``"osqp"`` or ``"daqp"``.
    N, n, p : int
        Horizon, filter states, measured channels.
    nvar : int
        QP variables ``[U; t]`` (``N`` plus the heading slack, if any).
    Ts : float
        The controller's period (s).
    u_max, du_max : float
        Rudder magnitude bound (rad) and rate bound per period (rad).
    i_psi : int
        Index of the heading in the state.
    FO : (N + nh, n) array
        ``q = FO x_0`` with the heading rows' offsets ``O x_0`` below ``F x_0`` (slides eq. (16)).
    q_template : (nvar,) array
        The constant part of ``q`` (the slack's exact penalty), whose first ``N`` entries the step overwrites.
    H : (nvar, nvar) array, A_con : (m, nvar) array
        The QP's Hessian and constraint rows (``rhc.qp``: box rows, rate rows, heading rows).
    lower, upper : (m,) arrays
        Bound templates, with the first rate row at ``u_prev = 0`` and the heading rows at ``O x_0 = 0``.
    heading_row : int
        First heading row; ``nh`` rows follow (0 without a heading limit).
    nh : int
        Heading rows.
    slack_scale : float
        Unit of the heading slack variable (rad).
    A, B, C, Q, R : arrays
        The filter's model and noise covariances (slides eq. (17)-(18)).
    P_ss, P_post_ss, K_ss : arrays
        Stationary prior and posterior covariances and gain.
    S_ss_diag : (p,) array
        Diagonal of the stationary innovation covariance.
    M_ss, M_pred : arrays
        The stationary update ``[nu; x_post] = M_ss [x_prior; y]`` and the same with the deferred prediction,
        ``M_pred [x_post_prev; u; y]``.
    AB : (n, n + 1) array
        ``[A, B]``, the deferred stationary prediction.
    initial_state : (n, p) array
        The linear map ``y -> x`` of re-initialisation (``AugmentedModel.initial_state``).
    limits : (p,) array
        Physical range of each channel (``MEASUREMENT_LIMITS``).
    gate : float
        Chi-square gate.
    reinit_after : int
        Consecutive rejections before re-initialisation.
    innovation_memory : int
        Samples of the running innovation variance.
    reinit_inflation : float
        Covariance inflation on re-initialisation.
    frame_gating : bool
        Whether one gated channel rejects the frame.
    fault_kinds : tuple of str
        ``FAULT_KINDS``, in order.
    iteration_budget : int
        Solver iterations per step.
    command_delay : int
        ``RHCController.command_delay``: 1 if the step predicts across one period with the committed command
        before it plans, 0 if it plans from the measurement's instant.
    """

    solver: str
    N: int
    n: int
    p: int
    nvar: int
    Ts: float
    u_max: float
    du_max: float
    i_psi: int
    FO: np.ndarray
    q_template: np.ndarray
    H: np.ndarray
    A_con: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    heading_row: int
    nh: int
    slack_scale: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    P_ss: np.ndarray
    P_post_ss: np.ndarray
    K_ss: np.ndarray
    S_ss_diag: np.ndarray
    M_ss: np.ndarray
    M_pred: np.ndarray
    AB: np.ndarray
    initial_state: np.ndarray
    limits: np.ndarray
    gate: float
    reinit_after: int
    innovation_memory: int
    reinit_inflation: float
    frame_gating: bool
    fault_kinds: tuple[str, ...]
    iteration_budget: int
    command_delay: int


def describe(ctrl: RHCController) -> StepDescription:
    """The constants of ``ctrl.step`` (module docstring): filter (slides eq. (17)-(18)) and QP (16).

    Parameters
    ----------
    ctrl : RHCController
        A built controller; its present state (filter estimate, counters) is not part of the description.

    Returns
    -------
    StepDescription

    Raises
    ------
    ValueError
        If the controller uses what the C step does not cover (module docstring), or its model's
        ``initial_state`` is not the linear selection the C step applies.
    """
    if not isinstance(ctrl, RHCController):
        raise TypeError(f"ctrl must be an RHCController, got {type(ctrl).__name__}")
    if ctrl.solver not in EXPORTABLE_SOLVERS:
        raise ValueError(f"the C step embeds {' or '.join(EXPORTABLE_SOLVERS)}, not {ctrl.solver!r} "
                         "(the qpsolvers backends are for comparisons)")
    if ctrl.time_budget is not None:
        raise ValueError("the C step stops its solver by iteration count only (reproducible); build the "
                         "controller without time_budget")
    kf = ctrl.kalman
    if kf._initial_state is None:
        raise ValueError("the controller's filter has no initial_state map")
    return StepDescription(
        solver=ctrl.solver, N=ctrl.N, n=kf.n, p=kf.p, nvar=ctrl._nvar, Ts=ctrl.Ts, u_max=ctrl.u_max,
        du_max=ctrl.du_max, i_psi=ctrl._i_psi, FO=np.array(ctrl._FO), q_template=_q_template(ctrl),
        H=np.array(ctrl._H_qp),
        A_con=np.array(ctrl.A_con), lower=_template(ctrl, ctrl._l, ctrl._zl, -ctrl.du_max),
        upper=_template(ctrl, ctrl._u, ctrl._zu, ctrl.du_max), heading_row=ctrl._heading_rows.start,
        nh=ctrl._heading_rows.stop - ctrl._heading_rows.start, slack_scale=HEADING_SLACK_SCALE,
        A=kf.A.copy(), B=kf.B.copy(), C=kf.C.copy(), Q=kf.Q.copy(), R=kf.R.copy(), P_ss=kf._P_ss.copy(),
        P_post_ss=kf._P_post_ss.copy(), K_ss=kf._K_ss.copy(), S_ss_diag=np.array(kf._S_list),
        M_ss=kf._M_ss.copy(), M_pred=kf._M_pred.copy(), AB=kf._AB.copy(),
        initial_state=_initial_state_map(kf._initial_state, kf.n, kf.p), limits=kf.limits.copy(), gate=kf.gate,
        reinit_after=kf.reinit_after, innovation_memory=augmented_kf.INNOVATION_MEMORY,
        reinit_inflation=augmented_kf.REINIT_INFLATION, frame_gating=augmented_kf.FRAME_GATING,
        fault_kinds=tuple(FAULT_KINDS), iteration_budget=ctrl.iteration_budget,
        command_delay=ctrl.command_delay)


def _q_template(ctrl: RHCController) -> np.ndarray:
    if ctrl._q is not None:
        return np.array(ctrl._q)
    return np.zeros(ctrl._nvar)


def _template(ctrl: RHCController, bound: np.ndarray, heading: np.ndarray, rate: float) -> np.ndarray:
    # The bounds as reset() leaves them: only the first rate row and the heading rows change from step to step.
    out = np.array(bound)
    out[ctrl._rate_row] = rate
    out[ctrl._heading_rows] = heading
    return out


def _initial_state_map(initial_state, n: int, p: int) -> np.ndarray:
    """The matrix ``M`` with ``initial_state(y) = M y``, checked on the unit vectors and a random ``y``."""
    M = np.column_stack([np.asarray(initial_state(e), dtype=float).ravel() for e in np.eye(p)])
    y = np.random.default_rng(0).normal(size=p)
    if M.shape != (n, p) or not np.array_equal(np.asarray(initial_state(y), dtype=float).ravel(), M @ y):
        raise ValueError("the model's initial_state is not a linear selection of y; the C step cannot apply it")
    return M
