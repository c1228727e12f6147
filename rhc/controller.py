"""The constrained receding-horizon rudder-roll controller (slides "Summary of the proposed control strategy").

At each sampling instant ``k`` (every ``Ts = 0.25 s``) ``RHCController.step`` performs the slides' steps:

(i)   take the measurement ``y_k = [p, r, phi, psi]`` (slides eq. (9)) and the previous command ``u_{k-1}``;
(ii)  update the augmented Kalman filter with ``y_k`` (eq. (18)); its prediction (17) with ``u_{k-1}`` was
      done at the end of the previous step;
(iii) solve the QP (16), ``min 1/2 U'HU + U'F x_{k|k}`` subject to ``L U <= W(u_{k-1})``, with OSQP: the
      problem is set up once, and each step only updates ``q = F x_{k|k}`` and the two bounds of the first
      rate row (which carry ``u_{k-1}``), then solves warm-started from the shifted previous plan;
(iv)  apply ``u_k = u_0^{opt}`` (certainty equivalence) and predict the filter with it.

Safety. The returned command always satisfies ``|u_k| <= u_max`` and ``|u_k - u_{k-1}| <= du_max`` exactly:
the solver's ``u_0`` is projected onto that interval (OSQP meets bounds only to its tolerance). A result
that is not ``solved`` (infeasible, iteration limit, NaN) is never applied: the controller falls back to
the previous plan shifted by one step if it is still feasible, else it holds the rudder and moves it toward
zero at the rate limit; every fallback is counted. A previous command outside ``+-u_max`` (a manual
override, a user-supplied value) is taken as the magnitude-clipped angle the machinery can actually hold,
which keeps the QP feasible and the rate bound meaningful. NaN entries in ``y`` are left out of the
filter update (all NaN, or ``None``: predict only).
"""

from __future__ import annotations

import math
import time

import numpy as np
import osqp
from scipy import sparse

from estimation.augmented_kf import AugmentedKalmanFilter
from plant.units import DEG
from rhc.cost import RHCWeights, stage_weights, terminal_weight
from rhc.model import AugmentedModel
from rhc.qp import _check_horizon, condense, difference_matrix

OSQP_SOLVED = 1
DEFAULT_OSQP_SETTINGS = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "max_iter": 4000,
    "polishing": False,
    "warm_starting": True,
    "check_termination": 5,
    "adaptive_rho": True,
    # A fixed interval: the default (0) times the setup and adapts on wall-clock, which is not reproducible,
    # and missed the optimum within 4000 iterations for large states (e.g. p = phi = 1 at N = 2).
    "adaptive_rho_interval": 25,
    "verbose": False,
}


class RHCController:
    """Receding-horizon rudder-roll controller with an augmented Kalman filter and OSQP.

    Parameters
    ----------
    model : AugmentedModel
        Augmented model of slides eq. (15) (ship part and identified shaping filter).
    process_noise : (7, 7) array
        Covariance of ``w_k`` for the Kalman filter (``R_w`` of eq. (17)).
    measurement_noise : (4, 4) array
        Covariance of the sensor noise ``n_k`` (``R_v`` of eq. (18)).
    weights : RHCWeights
        Output weights ``Q, S`` and input weight ``R`` (slides eq. (11)).
    horizon : int
        Prediction horizon ``N`` (>= 1), default 10 (the slides' choice).
    u_max : float
        Rudder magnitude bound (rad, > 0), default 25 deg.
    rate : float
        Rudder rate bound (rad/s, > 0), default 20 deg/s; ``du_max = rate * Ts``.
    osqp_settings : dict, optional
        Overrides of ``DEFAULT_OSQP_SETTINGS``.
    solver : {"osqp", "daqp"}
        QP backend. OSQP (the default, as the design calls for) or a persistent ``daqp.Model`` (dual
        active-set, exact on these small QPs and about ten times faster; ``benchmarks/solver_timing.py``).
    """

    def __init__(self, model: AugmentedModel, process_noise, measurement_noise,
                 weights: RHCWeights | None = None, horizon: int = 10, u_max: float = 25 * DEG,
                 rate: float = 20 * DEG, osqp_settings: dict | None = None, solver: str = "osqp") -> None:
        if not isinstance(model, AugmentedModel):
            raise ValueError("model must be an AugmentedModel")
        self.N = _check_horizon(horizon)
        if not (math.isfinite(u_max) and u_max > 0):
            raise ValueError(f"u_max must be positive, got {u_max}")
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"rate must be positive, got {rate}")
        if solver not in ("osqp", "daqp"):
            raise ValueError(f"solver must be 'osqp' or 'daqp', got {solver!r}")
        self.solver = solver
        self.model = model
        self.weights = weights or RHCWeights()
        self.u_max = float(u_max)
        self.du_max = float(rate) * model.Ts
        self.Ts = model.Ts
        self.kalman = AugmentedKalmanFilter(model.A, model.B, model.C, process_noise, measurement_noise)
        w = self.weights
        self.Qbar, self.Rbar, self.Tbar = stage_weights(model.A, model.B, model.C, w.Q, w.S, np.array([[w.R]]))
        self.P = terminal_weight(model.A, model.B, self.Qbar, self.Rbar, self.Tbar)
        self.H, self.F = condense(model.A, model.B, self.Qbar, self.Rbar, self.Tbar, self.P, self.N)
        N = self.N
        self._A_con = np.vstack([np.eye(N), difference_matrix(N)])
        self._l = np.concatenate([np.full(N, -self.u_max), np.full(N, -self.du_max)])
        self._u = np.concatenate([np.full(N, self.u_max), np.full(N, self.du_max)])
        self._settings = dict(DEFAULT_OSQP_SETTINGS)
        self._settings.update(osqp_settings or {})
        self._P_csc = sparse.triu(sparse.csc_matrix(self.H), format="csc")
        self._A_csc = sparse.csc_matrix(self._A_con)
        self.reset()

    def reset(self, x0=None) -> None:
        """Restart: filter at ``x0`` (default zero), previous command 0, empty plan, counters cleared.

        The OSQP problem is set up afresh so that its adapted step size and duals do not carry over, and a
        reset controller repeats a run exactly.
        """
        if self.solver == "osqp":
            self._solver = osqp.OSQP()
            self._solver.setup(P=self._P_csc, q=np.zeros(self.N), A=self._A_csc, l=self._l, u=self._u,
                               **self._settings)
        else:
            try:
                import daqp
            except ImportError as exc:
                raise ValueError("solver='daqp' needs the daqp package (pip install daqp)") from exc
            # DAQP takes the first N bounds as simple bounds on U and the rest as rows of E.
            self._solver = daqp.Model()
            self._solver.setup(np.array(self.H), np.zeros(self.N), difference_matrix(self.N), self._u.copy(),
                               self._l.copy(), np.zeros(2 * self.N, dtype=np.int32))
        self.kalman.reset(x0)
        self.u_prev = 0.0
        self._plan = np.zeros(self.N)
        self.fallback_count = 0
        self.steps = 0
        self.last_status = "not run"
        self.last_iterations = 0
        self.last_solve_time = 0.0
        self.last_used_fallback = False

    @property
    def predicted_inputs(self) -> np.ndarray:
        """The plan ``[u_0 .. u_{N-1}]`` of the last step (rad).

        Every entry is within ``+-u_max``; ``u_0`` meets the rate bound exactly, later steps of the plan to the
        solver's tolerance.
        """
        return self._plan.copy()

    def project(self, u: float, u_prev: float) -> float:
        """Closest ``v`` to ``u`` with ``|v| <= u_max`` and ``|v - u_prev| <= du_max`` in floating point.

        ``u_prev`` must already lie within ``+-u_max``. Rounding of ``u_prev +- du_max`` can leave the
        difference one ulp above ``du_max``; the loop steps back toward ``u_prev`` until it holds exactly.
        """
        lo, hi = max(-self.u_max, u_prev - self.du_max), min(self.u_max, u_prev + self.du_max)
        v = min(max(u, lo), hi)
        while abs(v - u_prev) > self.du_max:
            v = math.nextafter(v, u_prev)
        return v

    def _feasible(self, plan: np.ndarray, u_prev: float) -> bool:
        tol = 1e-12
        steps = np.diff(np.concatenate(([u_prev], plan)))
        return bool(np.all(np.isfinite(plan)) and np.all(np.abs(plan) <= self.u_max + tol)
                    and np.all(np.abs(steps) <= self.du_max + tol))

    def _fallback(self, u_prev: float) -> np.ndarray:
        shifted = np.concatenate((self._plan[1:], self._plan[-1:]))
        if self._feasible(shifted, u_prev):
            shifted[0] = self.project(shifted[0], u_prev)
            return shifted
        plan = np.empty(self.N)
        u = u_prev
        for j in range(self.N):
            u = self.project(0.0, u)
            plan[j] = u
        return plan

    def solve(self, x0, u_prev: float) -> np.ndarray:
        """Solve the QP (16) for state ``x0`` and previous command ``u_prev``; return a feasible plan.

        Updates ``last_status``, ``last_iterations``, ``last_solve_time`` and the fallback counters.

        Raises
        ------
        ValueError
            If ``x0`` is not a finite state of the model or ``u_prev`` is not finite and within ``+-u_max``
            (OSQP would silently reject bounds with ``l > u`` or NaN).
        """
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.model.n,) or not np.all(np.isfinite(x0)):
            raise ValueError(f"x0 must be {self.model.n} finite numbers")
        if not (math.isfinite(u_prev) and abs(u_prev) <= self.u_max):
            raise ValueError(f"u_prev must be finite and within +-u_max, got {u_prev}")
        return self._solve(x0, u_prev)

    def _solve(self, x0: np.ndarray, u_prev: float) -> np.ndarray:
        # step() calls this directly: its x0 is the filter's (always finite) estimate, its u_prev is clipped.
        self._l[self.N], self._u[self.N] = u_prev - self.du_max, u_prev + self.du_max
        q = self.F @ x0
        t0 = time.perf_counter()
        if self.solver == "osqp":
            self._solver.update(q=q, l=self._l, u=self._u)
            self._solver.warm_start(x=np.concatenate((self._plan[1:], self._plan[-1:])))
            res = self._solver.solve(raise_error=False)
            self.last_solve_time = time.perf_counter() - t0
            self.last_status = res.info.status
            self.last_iterations = int(res.info.iter)
            x, solved = res.x, res.info.status_val == OSQP_SOLVED
        else:
            self._solver.update(f=q, bupper=self._u, blower=self._l)
            x, _, flag, info = self._solver.solve()
            self.last_solve_time = time.perf_counter() - t0
            solved = flag == 1
            self.last_status = "solved" if solved else f"daqp exitflag {flag}"
            self.last_iterations = int(info.get("iterations", 0))
        if solved and x is not None and np.all(np.isfinite(x)):
            plan = np.clip(np.asarray(x, dtype=float), -self.u_max, self.u_max)
            plan[0] = self.project(plan[0], u_prev)
            self.last_used_fallback = False
        else:
            plan = self._fallback(u_prev)
            self.fallback_count += 1
            self.last_used_fallback = True
        return plan

    def step(self, y, u_prev: float | None = None) -> float:
        """One control period: measurement in, rudder command (rad) out.

        Parameters
        ----------
        y : array_like (4,) or None
            ``[p, r, phi, psi]`` in rad/s and rad. NaN entries (dropouts) are skipped by the filter;
            ``None`` means no measurement at all this period.
        u_prev : float, optional
            The rudder command actually applied last period, if it differs from this controller's own
            (e.g. after a manual override). Values outside ``+-u_max`` are clipped to it; NaN is ignored.

        Returns
        -------
        float
            ``u_k`` with ``|u_k| <= u_max`` and ``|u_k - u_{k-1}| <= du_max``.
        """
        if y is not None:
            y = np.asarray(y, dtype=float).ravel()
            if y.size != 4:
                raise ValueError(f"y must be [p, r, phi, psi] (4 entries), got {y.size}")
        if u_prev is not None and math.isfinite(u_prev):
            self.u_prev = min(max(float(u_prev), -self.u_max), self.u_max)
        self.kalman.update(y)
        plan = self._solve(self.kalman.x, self.u_prev)
        u = float(plan[0])
        self._plan = plan
        self.u_prev = u
        self.kalman.predict(u)
        self.steps += 1
        return u
