"""The constrained receding-horizon rudder-roll controller (slides "Summary of the proposed control strategy").

At each sampling instant ``k`` (every ``Ts = 0.25 s``) ``RHCController.step`` performs the slides' steps:

(i)   take the measurement ``y_k = [p, r, phi, psi]`` (slides eq. (9)) and the previous command ``u_{k-1}``;
(ii)  update the augmented Kalman filter with ``y_k`` (eq. (18)); its prediction (17) with ``u_{k-1}`` was
      done at the end of the previous step;
(iii) solve the QP (16), ``min 1/2 U'HU + U'F x_{k|k}`` subject to ``L U <= W(u_{k-1})``, with OSQP (DAQP
      with a heading limit; ``solver``): the problem is set up once, and each step only updates
      ``q = F x_{k|k}`` and the two bounds of the first rate row (which carry ``u_{k-1}``), then solves
      warm-started from the shifted previous plan, within the step's iteration budget;
(iv)  apply ``u_k = u_0^{opt}`` (certainty equivalence) and predict the filter with it.

Safety. The returned command always satisfies ``|u_k| <= u_max`` and ``|u_k - u_{k-1}| <= du_max`` exactly:
the solver's ``u_0`` is projected onto that interval (OSQP meets bounds only to its tolerance). A result
that is not ``solved`` (infeasible, stopped by the step's budget, NaN) is never applied: the controller falls back to
the previous plan shifted by one step if it is still feasible, else it holds the rudder and moves it toward
zero at the rate limit; every fallback is counted. A previous command outside ``+-u_max`` (a manual
override, a user-supplied value) is taken as the magnitude-clipped angle the machinery can actually hold,
which keeps the QP feasible and the rate bound meaningful (``+-inf``, an override held at a stop, is
clipped the same way); a NaN previous command is ignored. NaN entries in ``y`` are left out of the filter
update (all NaN, or ``None``: predict only).

Fault tolerance. ``step`` never raises on bad data and never returns a command outside the bounds: the
filter screens each measurement channel (non-finite, beyond ``MEASUREMENT_LIMITS``, or a normalised
innovation outside the chi-square gate) and re-initialises itself from the measurements when a channel stays
rejected or its estimate stops being finite (``estimation.augmented_kf``); any exception, non-finite or
malformed result of the solver is a fallback. Every event is counted by kind in ``fault_counts``. Bad
*arguments* (wrong types or shapes, degrees where radians are expected) raise ``TypeError``/``ValueError``
naming the argument.

Sources: the slides [DeDona2004].
"""

from __future__ import annotations

import copy
import math
import time

import numpy as np

from estimation.augmented_kf import AugmentedKalmanFilter
from estimation.forecast import filtered_states
from plant.units import DEG
from rhc.backends import BUDGET_STATUS, make_backend
from rhc.cost import RHCWeights, stage_weights, terminal_weight
from rhc.interface import Telemetry
from rhc.model import MEASUREMENTS, AugmentedModel
from rhc.preview import PREVIEW_FAULT_KINDS, PreviewFusion
from rhc.qp import check_horizon, condense, output_prediction, rudder_bounds, slack_rows

# The slides' rudder limits: the bounds of a controller whose model was built from matrices, without a hull.
DEFAULT_U_MAX = 25 * DEG
DEFAULT_RATE = 20 * DEG
# Bounds larger than these are almost certainly degrees passed as radians.
MAX_ANGLE = math.pi / 2
MAX_RATE = 2.0
# Physical range of each measured channel [p, r, phi, psi] (rad/s, rad): far beyond anything the ship does
# (roll rate 115 deg/s, yaw rate 29 deg/s, roll 80 deg), so only corrupted values are cut; heading is unbounded
# (unwrapped) but must be finite and below 1e4 rad.
MEASUREMENT_LIMITS = (2.0, 0.5, 1.4, 1e4)
FAULT_KINDS = ("measurement_nonfinite", "measurement_out_of_range", "measurement_gated", "filter_reinitialised",
               "filter_exception", "solver_exception", "solver_not_solved", "solver_nonfinite", "budget_exceeded",
               "u_prev_ignored", "u_prev_clipped") + PREVIEW_FAULT_KINDS
_OSQP_POSITIVE = ("rho", "sigma", "eps_abs", "eps_rel", "eps_prim_inf", "eps_dual_inf",
                  "adaptive_rho_tolerance", "adaptive_rho_fraction", "delta")
_OSQP_COUNTS = ("check_termination", "adaptive_rho_interval", "polish_refine_iter", "scaling")
# The step's budget is given as iteration_budget / time_budget, never through osqp_settings.
_OSQP_BUDGET_KEYS = ("max_iter", "time_limit")
DEFAULT_OSQP_SETTINGS = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "polishing": False,
    "warm_starting": True,
    "check_termination": 5,
    "adaptive_rho": True,
    # A fixed interval: the default (0) times the setup and adapts on wall-clock, which is not reproducible,
    # and missed the optimum within 4000 iterations for large states (e.g. p = phi = 1 at N = 2).
    "adaptive_rho_interval": 25,
    "verbose": False,
}
HEADING_CONSTRAINTS = ("soft", "hard")
# Exact-penalty weight of the heading slack (cost per rad of excess). It must exceed the sum of the hard
# constraint's multipliers: over 3 case-B realisations of 300 s (N = 10, default weights, 5 deg) that sum
# reached 170, so the margin is about 6x.
HEADING_PENALTY = 1e3
# Quadratic weight on the slack (cost per rad^2): it does not change the exact penalty (the slope at s = 0 is
# still HEADING_PENALTY) and it conditions the QP for OSQP. Over 600 case-B steps OSQP (warm-started, default
# settings) hit its iteration limit on 4 steps with 1e-3, on none with 1e4 (174 iterations on average).
HEADING_SLACK_WEIGHT = 1e4
# Unit of the slack variable (rad): of the order of the rudder's effect on the predicted heading (G's entries,
# 1e-3..2e-2 rad per rad at N = 10). With the slack in rad OSQP hit its iteration limit on 21 % of those steps.
HEADING_SLACK_SCALE = 1e-2
# The step's default iteration budget (``iteration_budget``). DAQP's grows with the QP's size (active-set
# changes): over 100800 closed-loop steps per configuration (``benchmarks/step_latency.py``, cases A and B, N = 10
# and 30, with and without a 5 deg heading limit) it needed at most 120 iterations at N = 30 and 40 at N = 10.
# OSQP (ADMM) has a long tail: without a heading limit a median of 35-140 iterations and a p99.9 of 245-860, so
# its budget is about 20x its median step, and a step it stops costs a fallback; with a heading limit it needs a
# median of 150-800 iterations and up to thousands (there DAQP is the default): a budget of 4000 stops 0.02-9 %
# of the steps at 0.3 point of roll at most, 2000 stops 0.2-16 % at up to 0.75 point.
OSQP_ITERATION_BUDGET = 500
OSQP_HEADING_ITERATION_BUDGET = 4000
# The longest horizon "auto" solves with OSQP (the design's solver); beyond it, DAQP (``solver``).
OSQP_MAX_AUTO_HORIZON = 20
DAQP_ITERATIONS_PER_VARIABLE = 5
DAQP_MIN_ITERATION_BUDGET = 100
# OSQP's sigma with a heading bound (default 1e-6): case B, N = 30, 5 deg, 1200 steps, seeds 2 and 15: largest
# iteration count per step 8755 and 5645 with the default, 2310 and 2985 with 1e-4 (medians 265 / 245 against
# 260 / 255; the same peaks and roll to 0.1).
HEADING_SIGMA = 1e-4
# Tightening of the heading bound by the heading forecast's uncertainty: the bound on psi_{k+j} is
# psi_max - kappa sigma_j (``heading_bounds``). The shipped controller's heading is its filter's forecast, which
# misses the large yaw moments of wave groups; with the exact loads over the horizon a 5 deg limit held to
# 5.00 deg. Case B, N = 30, 5 deg, seeds 7, 17, 18, 0, 2, 4 (largest peak, mean roll RMS reduction):
# kappa = 0 6.87 deg, 22.0 %; 0.5 5.25 deg, 21.1 %; 1 4.78 deg, 13.2 %; a uniform 4.5 deg bound 6.19 deg, 16.4 %.
HEADING_MARGIN = 0.5
# The tightened bound never goes below this fraction of psi_max (long horizons, where sigma_j grows large).
HEADING_FLOOR = 0.3


class RHCController:
    """Receding-horizon rudder-roll controller with an augmented Kalman filter and OSQP.

    Parameters
    ----------
    model : AugmentedModel
        Augmented model of slides eq. (15) (ship part and identified shaping filter).
    process_noise : (n, n) array
        Covariance of ``w_k`` for the Kalman filter (``R_w`` of eq. (17)); kept as ``process_noise``.
    measurement_noise : (4, 4) array
        Covariance of the sensor noise ``n_k`` (``R_v`` of eq. (18)); kept as ``measurement_noise``.

    weights : RHCWeights
        Output weights ``Q, S`` and input weight ``R`` (slides eq. (11)).
    horizon : int
        Prediction horizon ``N`` (>= 1), default 10 (the slides' choice).
    u_max : float, optional
        Rudder magnitude bound (rad, > 0). Default: the model's ``u_max``, the limit of the hull it was built
        for (``AugmentedModel.for_ship_load``); 25 deg (``DEFAULT_U_MAX``) for a model built from matrices,
        which knows no hull.
    rate : float, optional
        Rudder rate bound (rad/s, > 0); ``du_max = rate * Ts``. Default: the model's ``rate``; 20 deg/s
        (``DEFAULT_RATE``) for a model built from matrices.
    osqp_settings : dict, optional
        Overrides of ``DEFAULT_OSQP_SETTINGS`` (the attribute ``osqp_settings`` holds the settings in force).
    solver : {"auto", "osqp", "daqp", "qpsolvers:<name>"}
        QP backend (``rhc.backends``): OSQP (as the design calls for), a persistent ``daqp.Model`` (dual
        active-set, exact on these small QPs and faster; ``benchmarks/solver_timing.py``), or any installed
        qpsolvers solver (one fresh solve per step: for comparisons, not for speed). ``"auto"`` (default) is
        OSQP up to ``OSQP_MAX_AUTO_HORIZON`` without a heading limit on a hull model without the servo, else
        DAQP: with a heading limit, a long horizon or the servo state, OSQP's iterations reach its budget on
        some steps (each then a fallback) where DAQP's stay far below its own, with the same roll
        (``benchmarks/step_latency.py``; the figures are on the development page). The attribute
        ``solver`` holds the backend in force and ``backend`` the object (``solve(q, lower, upper, warm)``),
        which a fault-injection test may replace.
    heading_limit : float, optional
        Bound ``psi_max`` (rad, > 0) on the predicted heading deviation ``|psi_{k+j} - psi_ref|``,
        ``j = 1..N`` (``rhc.qp``); none by default.
    heading_constraint : {"soft", "hard"}
        ``"soft"`` (default): slacks with the exact penalty ``HEADING_PENALTY``, so the QP is always feasible
        and the bound holds whenever it can; ``"hard"``: a plain output constraint, and an infeasible QP
        falls back (``solver_not_solved``) like any other failed solve.
    heading_margin : float
        ``kappa`` (>= 0, default ``HEADING_MARGIN``): the bound on ``psi_{k+j}`` is tightened by ``kappa``
        standard deviations of the model's ``j``-step heading forecast (``heading_bounds``), so that the true
        heading, not only its forecast, stays within ``psi_max``; 0 imposes ``psi_max`` itself.
    iteration_budget : int, optional
        Most solver iterations of one step (OSQP's ``max_iter``, DAQP's ``iter_limit``); default
        ``OSQP_ITERATION_BUDGET`` for OSQP (``OSQP_HEADING_ITERATION_BUDGET`` with a heading limit),
        ``DAQP_ITERATIONS_PER_VARIABLE`` per QP variable (at least ``DAQP_MIN_ITERATION_BUDGET``) for DAQP.
        A solve stopped by it is not applied: the step returns its fallback and counts ``budget_exceeded``.
        Being a count, it keeps runs reproducible.
    time_budget : float, optional
        Most wall-clock seconds of one solve (OSQP's and DAQP's ``time_limit``); none by default. A real loop
        may add it to bound the step whatever the machine's load; runs that hit it are not reproducible.
        DAQP checks its limit between active-set iterations, so a solve of one or two iterations ends anyway.
        Either budget leaves the qpsolvers backend alone (it is for comparisons).
    command_delay : {0, 1}
        Periods between a measurement and the moment the command computed from it takes effect. 0 (default):
        at once, the slides' procedure. 1: one period later, as in a loop whose master exchanges values once
        per period after every unit has stepped (libcosim's fixed-step algorithm, ``rhc.studies.cosim``) or
        whose computation takes the whole period. The step then predicts the state one period ahead with the
        command already committed, ``x_{k+1|k} = A x_{k|k} + B u_{k-1}`` (eq. (17)), and plans from there;
        ``u_prev`` is that committed command (the one acting during the current period), which the rate
        bound counts from.

    Attributes
    ----------
    psi_ref : float
        Heading reference (rad) of the cost's heading term and of the heading constraint; set by
        ``step(y, psi_ref=...)``, 0 after ``reset``. Deviations are wrapped into ``[-pi, pi)``.
    last_heading_slack : float
        Largest slack of the last solve (rad): by how much the plan predicts the heading bound to be
        exceeded (0 when it holds or there is no bound).
    heading_bounds : (N,) array or None
        The bound on the predicted deviations ``|psi_{k+j} - psi_ref|``, ``j = 1..N`` (rad), after the
        tightening; None without a heading limit.
    preview_calibrated : bool
        Whether the preview fusion weighs by the load-forecast error measured on a record
        (``calibrate_preview``) rather than the model's.

    Notes
    -----
    Two pairs of matrices share letters in the sources: the cost weights of slides eq. (11)-(13) (``weights``
    with ``Q``, ``S``, ``R``; here ``Qbar``, ``Rbar``, ``Tbar`` and the terminal ``P``) and the noise
    covariances of eq. (17)-(18) (``R_w``, ``R_v``; filterpy's ``Q``, ``R`` inside ``kalman``). The
    controller names the latter ``process_noise`` and ``measurement_noise`` and never calls them Q or R.

    A controller is not copied nor pickled (a ``TypeError`` says so): a shallow copy would share its Kalman
    filter and solver workspace with the original, so that stepping one moves the other, and the solver's
    compiled workspace cannot be serialised. A second controller is built from the same arguments and handed
    over with ``warm_start`` (or ``reset``).
    """

    def __init__(self, model: AugmentedModel, process_noise, measurement_noise,
                 weights: RHCWeights | None = None, horizon: int = 10, u_max: float | None = None,
                 rate: float | None = None, osqp_settings: dict | None = None, solver: str = "auto",
                 heading_limit: float | None = None, heading_constraint: str = "soft",
                 heading_margin: float = HEADING_MARGIN, iteration_budget: int | None = None,
                 time_budget: float | None = None, command_delay: int = 0) -> None:
        if not isinstance(model, AugmentedModel):
            raise TypeError(f"model must be an AugmentedModel, got {type(model).__name__}")
        self.N = check_horizon(horizon)
        # The hull's own limits unless told otherwise; the slides' values only for a model that knows no hull.
        u_max = u_max if u_max is not None else model.u_max if model.u_max is not None else DEFAULT_U_MAX
        rate = rate if rate is not None else model.rate if model.rate is not None else DEFAULT_RATE
        self.u_max = _check_bound("u_max", u_max, MAX_ANGLE, "rad", "25 deg = 0.436 rad")
        rate = _check_bound("rate", rate, MAX_RATE, "rad/s", "20 deg/s = 0.349 rad/s")
        if not (solver in ("auto", "osqp", "daqp") or (isinstance(solver, str) and solver.startswith("qpsolvers:"))):
            raise ValueError(f"solver must be 'auto', 'osqp', 'daqp' or 'qpsolvers:<name>', got {solver!r}")
        if heading_limit is not None:
            heading_limit = _check_bound("heading_limit", heading_limit, MAX_ANGLE, "rad", "5 deg = 0.0873 rad")
        if solver == "auto":
            osqp_fits = heading_limit is None and self.N <= OSQP_MAX_AUTO_HORIZON and model.hull_size == 5
            solver = "osqp" if osqp_fits else "daqp"
        if heading_constraint not in HEADING_CONSTRAINTS:
            raise ValueError(f"heading_constraint must be one of {HEADING_CONSTRAINTS}, got {heading_constraint!r}")
        heading_margin = _real("heading_margin", heading_margin)
        if not (math.isfinite(heading_margin) and heading_margin >= 0):
            raise ValueError(f"heading_margin must be a finite number >= 0 (standard deviations), got {heading_margin}")
        if iteration_budget is not None and (isinstance(iteration_budget, bool)
                                             or not isinstance(iteration_budget, int | np.integer)
                                             or iteration_budget < 1):
            raise ValueError(f"iteration_budget must be a whole number >= 1 (solver iterations per step), "
                             f"got {iteration_budget!r}")
        if time_budget is not None:
            time_budget = _real("time_budget", time_budget)
            if not (math.isfinite(time_budget) and time_budget > 0):
                raise ValueError(f"time_budget must be a positive number of seconds, got {time_budget}")
        if isinstance(command_delay, bool) or command_delay not in (0, 1):
            raise ValueError(f"command_delay must be 0 or 1 (periods between a measurement and its command taking "
                             f"effect), got {command_delay!r}")
        if weights is not None and not isinstance(weights, RHCWeights):
            raise TypeError(f"weights must be an RHCWeights, got {type(weights).__name__}")
        n = model.n
        process_noise = _square("process_noise", process_noise, n, "one row per state of the model")
        measurement_noise = _square("measurement_noise", measurement_noise, 4, "[p, r, phi, psi]")
        self.solver = solver
        self.model = model
        self.weights = weights or RHCWeights()
        self.du_max = rate * model.Ts
        self.Ts = model.Ts
        self.kalman = AugmentedKalmanFilter(model.A, model.B, model.C, process_noise, measurement_noise,
                                            limits=MEASUREMENT_LIMITS, initial_state=model.initial_state)
        self.process_noise, self.measurement_noise = self.kalman.Q.copy(), self.kalman.R.copy()
        w = self.weights
        self.Qbar, self.Rbar, self.Tbar = stage_weights(model.A, model.B, model.C, w.Q, w.S, np.array([[w.R]]))
        self.P = terminal_weight(model.A, model.B, self.Qbar, self.Rbar, self.Tbar)
        self.H, self.F = condense(model.A, model.B, self.Qbar, self.Rbar, self.Tbar, self.P, self.N)
        self.heading_limit, self.heading_constraint = heading_limit, heading_constraint
        self.heading_margin = heading_margin
        self._i_psi = model.index("psi")
        self.heading_bounds = None if heading_limit is None else self._heading_bounds()
        self._fusion = None
        if model.load_input is not None and model.disturbance == "load":
            self._fusion = PreviewFusion(model, self.Qbar, self.Tbar, self.P, self.N,
                                         self._posterior_covariance(), self.process_noise)
        self._build_qp()
        self.osqp_settings = dict(DEFAULT_OSQP_SETTINGS)
        if heading_limit is not None:
            self.osqp_settings.update(sigma=HEADING_SIGMA)
        self.osqp_settings.update(_check_osqp_settings(osqp_settings))
        if iteration_budget is None:
            if solver == "daqp":
                iteration_budget = max(DAQP_MIN_ITERATION_BUDGET, DAQP_ITERATIONS_PER_VARIABLE * self._nvar)
            else:
                iteration_budget = OSQP_ITERATION_BUDGET if heading_limit is None else OSQP_HEADING_ITERATION_BUDGET
        self.iteration_budget = int(iteration_budget)
        self.time_budget = time_budget
        self.command_delay = int(command_delay)
        self.preview_calibrated = False
        self.reset()

    def _heading_bounds(self) -> np.ndarray:
        """``z_j = max(psi_max - kappa sigma_j, HEADING_FLOOR psi_max)``, ``j = 1..N``: ``sigma_j`` the standard
        deviation of the ``j``-step heading forecast, ``c (A^j P A^j' + sum_{i<j} A^i W A^i') c'``, from the
        filter's steady-state covariance ``P = (I - L C) Sigma`` after an update (``Sigma`` and ``L`` the filter's
        DARE solution and gain, eq. (17)-(18); ``W`` the process noise)."""
        A, C, W = self.model.A, self.model.C, self.process_noise
        S = self._posterior_covariance()
        c, z = C[3], np.empty(self.N)
        for j in range(self.N):
            S = A @ S @ A.T + W
            z[j] = self.heading_limit - self.heading_margin * math.sqrt(max(float(c @ S @ c), 0.0))
        return np.maximum(z, HEADING_FLOOR * self.heading_limit)

    def _posterior_covariance(self) -> np.ndarray:
        """The filter's steady-state covariance after an update, ``(I - L C) Sigma`` (eq. (17)-(18))."""
        prior, L = self.kalman.steady_state_prior_covariance, self.kalman.steady_state_gain()
        return prior - L @ self.model.C @ prior

    def _build_qp(self) -> None:
        """The QP's Hessian, rows and bound templates (``rhc.qp``: ``[U; s]``, box rows first)."""
        N = self.N
        A, lower, upper = rudder_bounds(N, self.u_max, self.du_max, 0.0)
        self._H_qp, self._FO, self._q = self.H, self.F, None
        if self.heading_limit is not None:
            O, G = output_prediction(self.model.A, self.model.B, self.model.C[3], N)
            if self.heading_constraint == "hard":
                A = np.vstack([A, G])
                lower = np.concatenate([lower, -self.heading_bounds])
                upper = np.concatenate([upper, self.heading_bounds])
                self._FO = np.vstack([self.F, O])
            else:
                A_s, l_s, u_s = slack_rows(G, self.heading_bounds, HEADING_SLACK_SCALE)
                z = np.zeros((N, 1))
                A = np.block([[A[:N], z], [z.T, np.ones((1, 1))], [A[N:], z], [A_s]])
                lower = np.concatenate([lower[:N], [0.0], lower[N:], l_s])
                upper = np.concatenate([upper[:N], [np.inf], upper[N:], u_s])
                sigma = HEADING_SLACK_SCALE
                self._H_qp = np.block([[self.H, z], [z.T, np.full((1, 1), HEADING_SLACK_WEIGHT * sigma**2)]])
                self._FO = np.vstack([self.F, O, O])
                self._q = np.concatenate([np.zeros(N), [HEADING_PENALTY * sigma]])
        self._FO_w = None
        if self._fusion is not None:
            F_w, G_w = self._fusion.F_w, self._fusion.G_w
            self._FO_w = np.vstack([F_w] + [G_w] * ((self._FO.shape[0] - N) // N))
        self._nvar = self._H_qp.shape[0]
        self._rate_row = self._nvar
        self._heading_rows = slice(self._nvar + N, A.shape[0])
        self.A_con, self._l, self._u = A, lower, upper
        self._zl, self._zu = lower[self._heading_rows].copy(), upper[self._heading_rows].copy()

    def __reduce_ex__(self, protocol):
        # copy.copy, copy.deepcopy and pickle all come here (class docstring: why none of them may proceed).
        raise TypeError("an RHCController cannot be copied or pickled: a copy would share its Kalman filter and "
                        "QP solver with the original (copy.copy) or cannot rebuild the solver's workspace "
                        "(copy.deepcopy, pickle); build another from the same arguments and hand it over with "
                        "warm_start(y, u) or reset()")

    def reset(self, x0=None) -> None:
        """Restart: filter at ``x0`` (default zero), previous command 0, empty plan, counters cleared.

        The OSQP problem is set up afresh so that its adapted step size and duals do not carry over, and a
        reset controller repeats a run exactly. ``x0`` is taken as a guess: the filter's innovation gate opens
        ``kalman.reinit_after`` samples later. To start where an open-loop record ends, use ``warm_start``.
        """
        self._l[self._rate_row], self._u[self._rate_row] = -self.du_max, self.du_max
        self._l[self._heading_rows], self._u[self._heading_rows] = self._zl, self._zu
        self.backend = make_backend(self.solver, self._H_qp, self.A_con, self._l, self._u, self.osqp_settings,
                                    self.iteration_budget, self.time_budget)
        self.kalman.reset(x0)
        self.u_prev = 0.0
        self.psi_ref = 0.0
        self.last_heading_slack = 0.0
        self._plan = np.zeros(self.N)
        self._slack = np.zeros(self._nvar - self.N)
        self._warm = np.zeros(self._nvar)
        self.fallback_count = 0
        self._faults = dict.fromkeys(FAULT_KINDS, 0)
        self.steps = 0
        self.last_status = "not run"
        self.last_iterations = 0
        self.last_solve_time = 0.0
        self.last_used_fallback = False
        self.last_preview_used = False
        self.preview_steps = 0

    def warm_start(self, y, u) -> None:
        """Start where an open-loop record ends: the hand-over before the slides' per-step procedure [DeDona2004].

        The controller is reset (``reset()``), then its Kalman filter is run over the record (update with
        ``y_k``, predict with the applied ``u_k``: eqs. (17)-(18)) and kept as the record leaves it: estimate,
        covariance and innovation statistics. Its gate is therefore open from the first live step once the
        record is longer than the filter's ``reinit_after`` samples; a restart from a guess (``reset(x0)``)
        waits that long. The counters start from zero (the record's rejections are the record's), and the
        previous command, where the rate bound starts, is the record's last clipped to ``+-u_max``.

        Parameters
        ----------
        y : array_like (n, 4)
            The record's measurements ``[p, r, phi, psi]`` (rad/s, rad), one row per control period; NaN
            entries are dropouts.
        u : array_like (n,)
            The rudder commands applied over the same periods (rad).

        Raises
        ------
        ValueError
            If the record is empty, the shapes disagree or a command is not finite.
        """
        y = np.asarray(y, dtype=float)
        u = np.asarray(u, dtype=float)
        if u.ndim != 1 or y.shape != (u.size, len(MEASUREMENTS)):
            raise ValueError(f"y must be (n, {len(MEASUREMENTS)}) and u (n,), got {y.shape} and {u.shape}")
        if u.size == 0:
            raise ValueError("the record to warm the filter on is empty (y and u have no rows)")
        if not np.all(np.isfinite(u)):
            raise ValueError("u (the record's rudder commands) must be finite (rad)")
        self.reset()
        self.kalman.run(y, u)
        self.kalman.clear_counters()
        self.u_prev = min(max(float(u[-1]), -self.u_max), self.u_max)

    @property
    def predicted_inputs(self) -> np.ndarray:
        """The plan ``[u_0, ..., u_{N-1}]`` of the last step (rad).

        Every entry is within ``+-u_max``; ``u_0`` meets the rate bound exactly, later steps of the plan to the
        solver's tolerance.
        """
        return self._plan.copy()

    def project(self, u: float, u_prev: float) -> float:
        """Closest ``v`` to ``u`` with ``|v| <= u_max`` and ``|v - u_prev| <= du_max`` in floating point.

        A ``u_prev`` outside ``+-u_max`` is first clipped to it (the angle the machinery can hold). Rounding
        of ``u_prev +- du_max`` can leave the difference one ulp above ``du_max``; the loop steps back toward
        ``u_prev`` until it holds exactly.

        Raises
        ------
        ValueError
            If ``u`` or ``u_prev`` is not a finite number (rad).
        """
        u, u_prev = _real("u", u), _real("u_prev", u_prev)
        if not (math.isfinite(u) and math.isfinite(u_prev)):
            raise ValueError(f"u and u_prev must be finite (rad), got {u} and {u_prev}")
        return self._project(u, min(max(u_prev, -self.u_max), self.u_max))

    def _project(self, u: float, u_prev: float) -> float:
        lo, hi = max(-self.u_max, u_prev - self.du_max), min(self.u_max, u_prev + self.du_max)
        v = min(max(u, lo), hi)
        while abs(v - u_prev) > self.du_max:
            v = math.nextafter(v, u_prev)
        return v

    def _feasible(self, plan: np.ndarray, u_prev: float) -> bool:
        # The solver's tolerance: a plan OSQP returned meets the bounds to about 1e-6 rad beyond its first move.
        tol = 1e-5
        steps = np.diff(np.concatenate(([u_prev], plan)))
        return bool(np.all(np.isfinite(plan)) and np.all(np.abs(plan) <= self.u_max + tol)
                    and np.all(np.abs(steps) <= self.du_max + tol))

    def _fallback(self, u_prev: float) -> np.ndarray:
        """The previous plan shifted by one step if it is still reachable from ``u_prev`` (to the solver's
        tolerance), else zero; either way projected move by move onto the bounds, so it is exactly feasible."""
        shifted = np.concatenate((self._plan[1:], self._plan[-1:]))
        target = shifted if self._feasible(shifted, u_prev) else np.zeros(self.N)
        plan = np.empty(self.N)
        u = u_prev
        for j in range(self.N):
            u = self._project(float(target[j]), u)
            plan[j] = u
        return plan

    def solve(self, x0, u_prev: float) -> np.ndarray:
        """Solve the QP (16) for state ``x0`` and previous command ``u_prev``; return a feasible plan.

        The heading of ``x0`` is taken relative to ``psi_ref`` (as in ``step``).

        Updates ``last_status``, ``last_iterations``, ``last_solve_time`` and the fallback counters.

        Raises
        ------
        ValueError
            If ``x0`` is not a finite state of the model or ``u_prev`` is not finite and within ``+-u_max``
            (OSQP would silently reject bounds with ``l > u`` or NaN).
        """
        x0 = _vector("x0", x0, self.model.n).copy()
        if not np.all(np.isfinite(x0)):
            raise ValueError(f"x0 must be {self.model.n} finite numbers")
        u_prev = _real("u_prev", u_prev)
        if not (math.isfinite(u_prev) and abs(u_prev) <= self.u_max):
            raise ValueError(f"u_prev must be finite and within +-u_max = {self.u_max:.4g} rad, got {u_prev}")
        return self._solve(x0, u_prev)

    def _solve(self, x0: np.ndarray, u_prev: float, w: np.ndarray | None = None) -> np.ndarray:
        # step() calls this directly: its x0 is the filter's (always finite) estimate, its u_prev is clipped;
        # w is the preview's correction of the forecast loads (rhc.preview), already checked.
        N, i = self.N, self._i_psi
        d = float(x0[i]) - self.psi_ref
        if not -math.pi <= d < math.pi:  # the heading deviation, wrapped into [-pi, pi)
            d = (d + math.pi) % (2 * math.pi) - math.pi
        x0[i] = d
        r = self._rate_row
        self._l[r], self._u[r] = u_prev - self.du_max, u_prev + self.du_max
        q = self._FO @ x0
        if w is not None:
            q += self._FO_w @ w.ravel()
        if self.heading_limit is not None:
            z, rows = q[N:], self._heading_rows
            np.subtract(self._zl, z, out=self._l[rows])
            np.subtract(self._zu, z, out=self._u[rows])
            if self._q is not None:
                self._q[:N] = q[:N]
                q = self._q
            else:
                q = q[:N]
        warm = self._warm
        warm[:N - 1], warm[N - 1] = self._plan[1:], self._plan[-1]
        if N < self._nvar:
            warm[N:] = self._slack
        kind = None
        t0 = time.perf_counter()
        try:
            x, solved, self.last_status, self.last_iterations = self.backend.solve(q, self._l, self._u, warm)
            self.last_status = str(self.last_status)
            if not solved and self.last_status.startswith(BUDGET_STATUS):
                kind = "budget_exceeded"
        except Exception as exc:  # noqa: BLE001 - whatever the solver does, the loop must go on
            self.last_status = f"solver exception: {type(exc).__name__}: {exc}"
            x, solved, kind = None, False, "solver_exception"
        self.last_solve_time = time.perf_counter() - t0
        if solved:
            # A copy (a backend may hand out its own buffer, which the next solve overwrites), read once as
            # Python floats: their sum is NaN or inf if any entry is, and on these ten-odd numbers lists beat
            # numpy's calls.
            try:
                full = np.array(x, dtype=float)
            except (TypeError, ValueError):
                full = None
            values = full.tolist() if full is not None and full.shape == (self._nvar,) else None
            if values is None or not math.isfinite(sum(values)):
                solved, kind = False, "solver_nonfinite"
            else:
                plan, moves = full[:N], values[:N]
        elif kind is None:
            kind = "solver_not_solved"
        if solved:
            # The solver meets the magnitude bound to its tolerance; the later moves (warm start, fallback)
            # are clipped onto it, the first is projected onto both bounds.
            u_max = self.u_max
            if max(moves) > u_max or min(moves) < -u_max:
                np.minimum(np.maximum(plan, -u_max, out=plan), u_max, out=plan)
            plan[0] = self._project(moves[0], u_prev)
            self.last_used_fallback = False
            if N < self._nvar:
                self._slack = np.maximum(full[N:], 0.0)
                self.last_heading_slack = max(0.0, values[N]) * HEADING_SLACK_SCALE
        else:
            self._slack[:] = 0.0
            self.last_heading_slack = 0.0
            plan = self._fallback(u_prev)
            self.fallback_count += 1
            self._faults[kind] += 1
            self.last_used_fallback = True
        return plan

    def calibrate_preview(self, y, u, load) -> np.ndarray:
        """Measure the filter's load-forecast error along a record and weigh previews by it (``rhc.preview``).

        The preview fusion weighs a preview against the filter's own forecast of the roll load by that
        forecast's relative error ``r_j`` at each lead. By default ``r_j`` is the model's; after this call it
        is the one measured on the record (``rhc.preview.PreviewFusion.calibrate``). Case B, seeds 0-19, N = 20:
        rho 0.85 / 0.70 previews then give 52.1 / 51.9 % roll RMS reduction against 51.2 / 51.0 % with the
        model's ``r_j`` and 51.9 % without preview; call it once after identification with the
        identification record.

        Parameters
        ----------
        y : (n_samples, 4) array
            Measurements ``[p, r, phi, psi]`` along the record.
        u : (n_samples,) array
            The rudder commands applied along it (rad).
        load : (n_samples,) array
            The roll load along it: ``LoadFilterEstimator.loads`` of the estimator fitted to the record.

        Returns
        -------
        (N,) array: the ``r_j`` now in use.

        Raises
        ------
        ValueError
            If the model takes no preview, or the arrays do not form one record of at least ``4 N`` samples.
        """
        if self._fusion is None:
            raise ValueError("this controller's model takes no preview: build it on the load-disturbance model "
                             "with load_input")
        y = np.asarray(y, dtype=float)
        u = np.asarray(u, dtype=float).ravel()
        if y.ndim != 2 or y.shape[1] != len(MEASUREMENTS) or u.shape[0] != y.shape[0]:
            raise ValueError(f"y must be (n_samples, {len(MEASUREMENTS)}) and u (n_samples,), got {y.shape} and "
                             f"{u.shape}")
        kalman = copy.deepcopy(self.kalman)
        kalman.reset(self.model.initial_state(y[0]))
        r = self._fusion.calibrate(filtered_states(kalman, y, u), load)
        self.preview_calibrated = True
        return r

    @property
    def telemetry(self) -> Telemetry:
        """What the last ``step`` did (``rhc.interface.Telemetry``)."""
        return Telemetry(self.last_status, self.last_iterations, self.last_solve_time, self.last_used_fallback,
                         self.fallback_count, self.fault_counts)

    @property
    def fault_counts(self) -> dict[str, int]:
        """Faults met since the last ``reset``, by kind (``FAULT_KINDS``): the filter's and the solver's."""
        rej = self.kalman.rejections
        out = dict(self._faults)
        out["measurement_nonfinite"] = rej["nonfinite"]
        out["measurement_out_of_range"] = rej["out_of_range"]
        out["measurement_gated"] = rej["gated"]
        out["filter_reinitialised"] = rej["reinitialised"]
        return out

    def step(self, y, u_prev: float | None = None, psi_ref: float | None = None, preview=None) -> float:
        """One control period: measurement in, rudder command (rad) out.

        Parameters
        ----------
        y : array_like (4,) or None
            ``[p, r, phi, psi]`` in rad/s and rad. NaN entries (dropouts) are skipped by the filter;
            ``None`` means no measurement at all this period.
        u_prev : float, optional
            The rudder command actually applied last period, if it differs from this controller's own
            (e.g. after a manual override). Values outside ``+-u_max`` (including ``+-inf``) are clipped to
            it; NaN is ignored. Both are counted in ``fault_counts``.
        psi_ref : float, optional
            New heading reference (rad, same convention as the measured ``psi``); kept as ``psi_ref`` for
            the following steps. The cost's heading term and the heading constraint act on the deviation
            from it, wrapped into ``[-pi, pi)``.
        preview : plant.sensors.preview.Preview, optional
            The newest wave-load forecast (leads relative to this measurement), fused with the filter's own
            load forecast and entering the QP's linear term only (``rhc.preview``). One that is late
            (``age > latency + update_period``), malformed, non-finite or absurd is ignored and counted in
            ``fault_counts``; the step is then the one without preview. ``preview_steps`` counts the steps
            that used one, ``last_preview_used`` says whether this one did.

        Raises
        ------
        TypeError, ValueError
            If ``y`` is not 4 real numbers (or None), ``u_prev`` is not a real number or ``psi_ref`` is not
            a finite one, or a preview is given to a controller whose model takes none (``model.load_input``
            None) or to one with ``command_delay`` 1: a programming error, not a sensor fault.

        Returns
        -------
        float
            ``u_k`` with ``|u_k| <= u_max`` and ``|u_k - u_{k-1}| <= du_max``.
        """
        if y is not None:
            y = _vector("y", y, 4)
        if u_prev is not None:
            self._override(_real("u_prev", u_prev))
        if psi_ref is not None:
            psi_ref = _real("psi_ref", psi_ref)
            if not math.isfinite(psi_ref):
                raise ValueError(f"psi_ref must be a finite heading in rad, got {psi_ref}")
            self.psi_ref = psi_ref
        try:
            self.kalman.update(y)
        except (FloatingPointError, np.linalg.LinAlgError, ValueError):
            self._faults["filter_exception"] += 1
            self.kalman.reinitialise(None if y is None else np.where(np.isfinite(y), y, np.nan))
        w = None
        if preview is not None:
            if self._fusion is None:
                raise ValueError("this controller's model takes no preview: build it on the load-disturbance "
                                 "model with load_input (rhc.model.load_columns)")
            if self.command_delay:
                raise ValueError("a preview's leads count from the measurement; the step with command_delay 1 "
                                 "plans from one period later and takes no preview")
            kind, w = self._fusion.fuse(preview, self.kalman.x)
            if kind is None:
                self.preview_steps += 1
            else:
                self._faults[kind] += 1
        self.last_preview_used = w is not None
        if self.command_delay:
            # The committed command acts over this period: predict across it, then plan from k + 1.
            self.kalman.predict(self.u_prev)
        plan = self._solve(self.kalman.x, self.u_prev, w)
        u = float(plan[0])
        self._plan = plan
        self.u_prev = u
        if not self.command_delay:
            self.kalman.predict(u)
        self.steps += 1
        return u

    def _override(self, u_prev: float) -> None:
        if math.isnan(u_prev):
            self._faults["u_prev_ignored"] += 1
            return
        clipped = min(max(u_prev, -self.u_max), self.u_max)
        if clipped != u_prev:
            self._faults["u_prev_clipped"] += 1
        self.u_prev = clipped


def _real(name: str, value) -> float:
    """``value`` as a float if it is a real number (not a bool, string, complex or array)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    return float(value)


def _vector(name: str, value, size: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be {size} real numbers, got {type(value).__name__}") from exc
    if arr.shape != (size,):
        raise ValueError(f"{name} must be a vector of {size} entries, got shape {arr.shape}")
    return arr


def _square(name: str, value, n: int, what: str) -> np.ndarray:
    try:
        M = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real {n}x{n} covariance, got {type(value).__name__}") from exc
    if M.shape != (n, n):
        raise ValueError(f"{name} must be {n}x{n} ({what}), got shape {M.shape}")
    return M


def _check_bound(name: str, value, largest: float, unit: str, example: str) -> float:
    value = _real(name, value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be positive and finite ({unit}), got {value}")
    if value > largest:
        raise ValueError(f"{name} = {value} {unit} looks like degrees: give it in {unit} (e.g. {example}); "
                         f"at most {largest:.3g} {unit} is accepted")
    return value


def _check_osqp_settings(settings) -> dict:
    if settings is None:
        return {}
    if not isinstance(settings, dict):
        raise TypeError(f"osqp_settings must be a dict, got {type(settings).__name__}")
    for key, value in settings.items():
        if key in _OSQP_BUDGET_KEYS:
            raise ValueError(f"osqp_settings[{key!r}]: give the step's budget as iteration_budget= (iterations) "
                             f"or time_budget= (seconds), which every backend applies")
        if key in _OSQP_POSITIVE and (isinstance(value, bool) or not isinstance(value, int | float)
                                      or not value >= 0 or not math.isfinite(value)):
            raise ValueError(f"osqp_settings[{key!r}] must be a finite number >= 0, got {value!r}")
        if key in _OSQP_COUNTS and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
            raise ValueError(f"osqp_settings[{key!r}] must be a whole number >= 0, got {value!r}")
    return dict(settings)
