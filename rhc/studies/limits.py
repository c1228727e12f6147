"""The achievable limit of one realisation: the clairvoyant constrained optimum of the rudder.

Knowing the wave loads of the evaluation window exactly, the best zero-order-hold rudder command sequence
``c = [c_0 .. c_{n-1}]`` (one per ``Ts``) minimises the roll on the simulation grid,

.. math::

    J(c) = \\frac{1}{n_g} \\sum_j \\phi_j^2 + \\frac{\\rho}{n} \\sum_i c_i^2
    \\quad\\text{s.t.}\\quad |c_i| \\le u_{max},\\quad |c_i - c_{i-1}| \\le \\dot\\delta_{max} T_s,

with ``c_{-1}`` the command handed over by the identification phase.

1. Linear QP. On the linearised hull with the servo lag (``plant.hulls.linearize``; state
   ``[v, p, r, phi, psi, delta]``, discretised at the simulation step), the roll is affine in the plan,
   ``phi = phi_free + G c``: ``phi_free`` is the response to the initial state and the realisation's exact
   sway force, roll and yaw moments, and column ``i`` of ``G`` the response to a unit command held over
   sample ``i`` (a shifted copy of one pulse response). With ``D`` the first-difference matrix the problem is
   the QP ``min 1/2 c' P c + q' c`` with ``P = 2 (G'G / n_g + rho I / n)``, ``q = 2 G' phi_free / n_g``,
   ``|c| <= u_max``, ``|D c - [c_{-1}, 0, ...]| <= rate Ts``, solved by OSQP (set up once).
2. Nonlinear refinement. The plan is played into the nonlinear simulator (the run's machinery); then
   Gauss-Newton steps with the linear sensitivity ``G`` (an iterative-learning-control step): with the
   simulated roll ``phi(c_k)``, solve the QP with ``q = 2 G'(phi(c_k) - G c_k) / n_g`` inside the trust region
   ``|c - c_k| <= r``, simulate, accept when the simulated ``J`` falls (else halve ``r``).

The nonlinear figure is the bound; the linear QP's own prediction is kept beside it. Variants relax one
bound or both (``"magnitude"``: angle bound only, ``"rate"``: rate bound only, ``"none"``), in the QP and in
the simulated machinery alike, to show which bound binds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import osqp
from scipy import sparse

from plant import seakeeping as sk
from plant.hulls.linearize import lateral_model
from rhc.interface import Telemetry
from rhc.model import discretize, with_servo

VARIANTS = ("both", "magnitude", "rate", "none")
# Weight of the mean square command against the mean square roll: small, it only makes the optimum unique.
RHO = 1e-3
# A relaxed bound in the variants: an angle the rudder never needs (it stalls at 23 deg) and a rate that
# never binds at Ts = 0.25 s.
RELAXED_ANGLE = math.pi / 2
RELAXED_RATE = 1000.0
OSQP_SETTINGS = {"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 200000, "polishing": True, "verbose": False,
                 "warm_starting": True}


@dataclass
class BoundResult:
    """The clairvoyant plan of one realisation and its figures (SI units, radians).

    Attributes
    ----------
    commands : (n,) plan, one command per ``Ts`` (rad)
    roll_rms, roll_rms_open : nonlinear roll RMS of the plan and of the open loop (rad)
    roll_rms_linear : roll RMS the linear model predicts for the linear QP's plan (rad)
    roll_rms_linear_playback : nonlinear roll RMS of the linear QP's plan before refinement (rad)
    cost_history : simulated cost ``J`` after each accepted iterate (the first is the linear plan's)
    variant : which bounds were applied
    """

    commands: np.ndarray
    roll_rms: float
    roll_rms_open: float
    roll_rms_linear: float
    roll_rms_linear_playback: float
    cost_history: list = field(default_factory=list)
    variant: str = "both"

    @property
    def reduction_pct(self) -> float:
        return sk.reduction(self.roll_rms, self.roll_rms_open)

    @property
    def linear_reduction_pct(self) -> float:
        """The linear model's figure for the linear plan (against the same open loop)."""
        return sk.reduction(self.roll_rms_linear, self.roll_rms_open)

    @property
    def linear_playback_reduction_pct(self) -> float:
        return sk.reduction(self.roll_rms_linear_playback, self.roll_rms_open)


class Plan:
    """A controller that plays a fixed command sequence (``rhc.interface.Controller``)."""

    telemetry = Telemetry()

    def __init__(self, commands) -> None:
        self.commands = np.asarray(commands, dtype=float)
        self.k = 0

    def step(self, y, u_prev=None) -> float:
        u = float(self.commands[min(self.k, self.commands.size - 1)])
        self.k += 1
        return u

    def reset(self, x0=None) -> None:
        self.k = 0


def servo_model(vessel, rudder, speed: float, time_constant: float, dt: float):
    """``(A, B, E)`` at step ``dt`` of the linear hull with a first-order servo, state ``[v, p, r, phi, psi, delta]``.

    ``B`` maps the held command, ``E`` (6x3) the held loads ``[Y, K, N]``. With ``time_constant = 0`` the
    rudder follows the command at once and ``delta`` is the command itself.
    """
    A5, B5, E5 = lateral_model(vessel, rudder, speed)
    if time_constant > 0:
        A, B, E = with_servo(A5, B5, E5, time_constant)
        Ad, BE = discretize(A, np.hstack([B, E]), dt)
        return Ad, BE[:, :1], BE[:, 1:]
    Ad, BE = discretize(A5, np.hstack([B5, E5]), dt)
    Af = np.zeros((6, 6))
    Af[:5, :5] = Ad
    Bf = np.zeros((6, 1))
    Bf[:5] = BE[:, :1]
    Bf[5, 0] = 1.0
    Ef = np.zeros((6, 3))
    Ef[:5] = BE[:, 1:]
    return Af, Bf, Ef


def _simulate_linear(A, B, E, x0, c_grid, loads, state: int = 3) -> np.ndarray:
    """State ``state`` (default 3, the roll; 4 is the heading) on the grid (n_g + 1 points) of
    ``x_{j+1} = A x_j + B c_j + E w_j`` from ``x0``."""
    n = c_grid.size
    X = np.empty((n + 1, A.shape[0]))
    X[0] = x0
    drive = B[:, 0][None, :] * c_grid[:, None] + loads @ E.T
    x = x0.copy()
    for j in range(n):
        x = A @ x + drive[j]
        X[j + 1] = x
    return X[:, state]


class ClairvoyantBound:
    """The clairvoyant bound of one ``rhc.studies.experiment.Realisation``.

    The problem it solves is stated in the module docstring, shown below.

    Parameters
    ----------
    realisation : Realisation
        Identification done; its simulator, hand-over state and evaluation window are used.
    variant : {"both", "magnitude", "rate", "none"}
        Which rudder bounds apply.
    rho : float
        Command weight of ``J`` (default ``RHO``).
    """

    def __init__(self, realisation, variant: str = "both", rho: float = RHO) -> None:
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        if not (math.isfinite(rho) and rho > 0):
            raise ValueError(f"rho must be positive, got {rho}")
        self.real, self.variant, self.rho = realisation, variant, float(rho)
        cfg = realisation.config
        self.u_max = RELAXED_ANGLE if variant in ("rate", "none") else cfg.u_max
        self.rate = RELAXED_RATE if variant in ("magnitude", "none") else cfg.rate
        self.du_max = self.rate * cfg.Ts
        sim = realisation.sim
        machinery = dict(sim.machinery, max_angle=self.u_max, max_rate=self.rate)
        self.sim = replace(sim, machinery=machinery) if (self.u_max, self.rate) != (cfg.u_max, cfg.rate) else sim
        self.sub = int(round(cfg.Ts / cfg.dt))
        self.n = int(round(cfg.duration / cfg.Ts))
        self.c_prev = float(np.clip(realisation.ident.command[-1], -self.u_max, self.u_max))
        self._linearise()
        self._setup_qp()

    def _linearise(self) -> None:
        real, cfg = self.real, self.real.config
        T = real.sim.machinery_settings["time_constant"]
        A, B, E = servo_model(cfg.vessel, cfg.rudder, cfg.scenario.speed, T, cfg.dt)
        ng = self.n * self.sub
        t = cfg.identification + cfg.dt * np.arange(ng)
        loads = np.column_stack(real.sim.loads.forces(t)) if real.sim.loads is not None else np.zeros((ng, 3))
        x0 = np.concatenate([real.x_id[1:6], [real.d_id]])
        self.phi_free = _simulate_linear(A, B, E, x0, np.zeros(ng), loads)
        pulse = np.zeros(ng)
        pulse[:self.sub] = 1.0
        g = _simulate_linear(A, B, E, np.zeros(6), pulse, np.zeros((ng, 3)))
        G = np.zeros((ng + 1, self.n))
        for i in range(self.n):
            G[i * self.sub:, i] = g[:ng + 1 - i * self.sub]
        self.G = G
        self.ng = ng + 1

    def _setup_qp(self) -> None:
        n, G = self.n, self.G
        # The QP is scaled by the number of grid points (J * n_g): the same minimiser, with gradients of order
        # one, so that OSQP's absolute tolerance is meaningful.
        P = 2.0 * (G.T @ G + self.rho * self.ng / n * np.eye(n))
        # The first block is the angle bound merged with the trust region (+-inf where neither applies).
        self._has_rate = self.variant in ("both", "rate")
        rows = [sparse.eye(n)] + ([sparse.eye(n) - sparse.eye(n, k=-1)] if self._has_rate else [])
        self._A = sparse.vstack(rows, format="csc")
        self._P = sparse.triu(sparse.csc_matrix(P), format="csc")
        self._solver = osqp.OSQP()
        lo, hi = self._bounds(None, math.inf)
        self._solver.setup(P=self._P, q=self._q(self.phi_free, np.zeros(n)), A=self._A, l=lo, u=hi,
                           **OSQP_SETTINGS)

    def _q(self, phi, c) -> np.ndarray:
        return 2.0 * self.G.T @ (phi - self.G @ c)

    def _bounds(self, center, radius: float) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        box = self.u_max if self.variant in ("both", "magnitude") else math.inf
        lo, hi = np.full(n, -box), np.full(n, box)
        if center is not None:
            lo, hi = np.maximum(lo, center - radius), np.minimum(hi, center + radius)
        parts_lo, parts_hi = [lo], [hi]
        if self._has_rate:
            rlo, rhi = np.full(n, -self.du_max), np.full(n, self.du_max)
            rlo[0] += self.c_prev
            rhi[0] += self.c_prev
            parts_lo.append(rlo)
            parts_hi.append(rhi)
        return np.concatenate(parts_lo), np.concatenate(parts_hi)

    def _solve(self, q, lo, hi, warm=None) -> np.ndarray:
        self._solver.update(q=q, l=lo, u=hi)
        if warm is not None:
            self._solver.warm_start(x=warm)
        res = self._solver.solve(raise_error=False)
        if res.info.status_val not in (1, 2) or res.x is None or not np.all(np.isfinite(res.x)):
            raise RuntimeError(f"clairvoyant QP not solved: {res.info.status}")
        return self.project(np.asarray(res.x, dtype=float))

    def project(self, c) -> np.ndarray:
        """``c`` made exactly feasible in floating point (the solver meets the bounds to its tolerance only)."""
        c = np.clip(np.asarray(c, dtype=float), -self.u_max, self.u_max)
        if self._has_rate:
            prev, du = self.c_prev, self.du_max
            for i in range(c.size):
                v = min(max(c[i], prev - du), prev + du)
                while abs(v - prev) > du:  # prev +- du can round one ulp outside
                    v = math.nextafter(v, prev)
                c[i] = prev = v
        return c

    def cost(self, phi, c) -> float:
        """``J`` of the module docstring for a roll record ``phi`` (grid) and plan ``c``."""
        return float(np.mean(np.asarray(phi) ** 2) + self.rho * np.mean(np.asarray(c) ** 2))

    def play(self, c):
        """Simulate plan ``c`` on the nonlinear hull from the hand-over state; returns the ``SimulationResult``."""
        real, cfg = self.real, self.real.config
        res, _, _ = self.sim.run(Plan(c), cfg.duration, cfg.identification, real.x_id, real.d_id, None, cfg.Ts)
        return res

    def solve(self, iterations: int = 6, radius: float = 0.05) -> BoundResult:
        """The linear QP, then up to ``iterations`` refinement steps with trust radius ``radius`` (rad).

        A refinement step re-linearises about the last plan's simulated roll and solves the QP within
        ``+-radius`` of that plan (and the rudder bounds); the trial is kept if its simulated ``J`` is lower,
        else the radius is halved. Defaults: 6 steps, 0.05 rad.
        """
        if isinstance(iterations, bool) or not float(iterations).is_integer() or iterations < 0:
            raise ValueError(f"iterations must be an integer >= 0, got {iterations}")
        if not (math.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be positive (rad), got {radius}")
        lo, hi = self._bounds(None, math.inf)
        c = self._solve(self._q(self.phi_free, np.zeros(self.n)), lo, hi)
        phi_lin = self.phi_free + self.G @ c
        res = self.play(c)
        J = self.cost(res.roll, c)
        history = [J]
        linear_playback = sk.rms(res.roll)
        for _ in range(int(iterations)):
            lo, hi = self._bounds(c, radius)
            trial = self._solve(self._q(res.roll, c), lo, hi, warm=c)
            res_t = self.play(trial)
            J_t = self.cost(res_t.roll, trial)
            if J_t < J:
                c, res, J = trial, res_t, J_t
                history.append(J)
            else:
                radius *= 0.5
        if "open" not in self.real.results:
            self.real.evaluate("open")
        open_rms = sk.rms(self.real.results["open"].roll)
        return BoundResult(c, sk.rms(res.roll), open_rms, sk.rms(phi_lin), linear_playback, history, self.variant)


def clairvoyant_bound(realisation, variant: str = "both", iterations: int = 6, rho: float = RHO) -> BoundResult:
    """The clairvoyant bound of ``realisation``: ``ClairvoyantBound(realisation, ...).solve()`` in one call.

    The problem it solves is stated in the module docstring, shown below.
    """
    return ClairvoyantBound(realisation, variant, rho).solve(iterations)
