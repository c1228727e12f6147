"""Augmented-state Kalman filter of the receding-horizon controller (slides eq. (9), (15), (17)-(18)).

The state ``x = [v, p_c, r, phi_c, psi, phi_w, p_w]`` of the augmented model (``rhc.model``) is estimated
from ``y = [p_c + p_w, r, phi_c + phi_w, psi] + n`` with the standard Kalman recursion:

Prediction (slides eq. (17)):

.. math::  \\hat x_{k|k-1} = A \\hat x_{k-1|k-1} + B u_{k-1}, \\qquad \\Sigma_{k|k-1} = A \\Sigma_{k-1|k-1} A^T + R_w.

Measurement update (slides eq. (18)):

.. math::

    L_k = \\Sigma_{k|k-1} C^T (C \\Sigma_{k|k-1} C^T + R_v)^{-1},\\quad
    \\hat x_{k|k} = \\hat x_{k|k-1} + L_k (y_k - C \\hat x_{k|k-1}),\\quad
    \\Sigma_{k|k} = (I - L_k C) \\Sigma_{k|k-1}.

Measurement gating (fault tolerance). Before the update each channel is checked: a non-finite value, a
value beyond the channel's physical range (``limits``) or a normalised innovation
``nu_i^2 / s_i^2 > gate`` leaves that channel out of the update. The yardstick
``s_i^2 = max(S_ii, \\hat\\sigma_i^2)`` is the model's innovation variance ``S = C Sigma C^T + R_v`` (a
chi-square test with one degree of freedom) or, where the model underrates it, the channel's running innovation
variance over the accepted samples of the last ``INNOVATION_MEMORY`` samples. A channel outside the gate
rejects the whole frame (``FRAME_GATING``: a corrupted frame seldom spoils one channel only; a sign-flipped
frame whose roll rate passed the gate cost 5 points of roll reduction over the next 20 s). Rejections are
counted in ``rejections`` (the gate opens ``reinit_after`` samples after
a (re)start, when the prior is no longer a guess). If some channel stays rejected for
``reinit_after`` consecutive samples (a stuck or biased sensor, or a filter that has lost the ship), the
filter is re-initialised from the present measurement (``initial_state(y)``, default the minimum-norm
``x`` with ``C x = y``) with an inflated covariance, so that no fault can freeze it for ever. A non-finite
estimate (an overflow) also re-initialises it. None of this happens on clean data (``tests/test_faults.py``).

The recursion is filterpy's ``KalmanFilter`` (which uses the Joseph form of the covariance update). While
the prior covariance equals the stationary one (the DARE solution, which is also the default ``P0``) the
gain is constant, so filterpy's ``update_steadystate``/``predict_steadystate`` give the same estimate without
recomputing ``P`` and ``K`` (a quarter of the cost, which matters on the 0.25 s control step). In that regime a
clean measurement's update is one product ``[nu; x_{k|k}] = M [x_{k-1|k-1}; u_{k-1}; y_k]``: the prediction is
deferred to it (or to reading ``x``), and the gate is tested on plain floats; ``tests/test_estimation.py``
checks it equal to filterpy's recursion. After a partial
or skipped update the full recursion runs until ``P`` has returned to the stationary value. Here
the process noise is called ``Q`` and the measurement noise ``R``, as filterpy names them (``R_w`` and
``R_v`` on the slides). A measurement with missing (NaN) entries updates with its finite entries only;
with none it predicts only, so NaN never enters the state.

Sources: the slides [DeDona2004].
"""

from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy import linalg

from plant.units import check_matrix

# Default chi-square gate per channel: a 6-sigma innovation (false alarm about 2e-9 per sample on a model
# that fits; the nonlinear hull's innovations stay well inside it, tests/test_faults.py).
GATE = 36.0
REINIT_AFTER = 8
# Memory (samples, 60 s) of each channel's running innovation variance, the gate's yardstick beside S: on the
# nonlinear hull in a seaway the innovations are far larger than the model's S says (yaw rate: 10 S-sigmas RMS,
# from the unmodelled wave yaw moment), so a gate on S alone would reject good data.
INNOVATION_MEMORY = 240
FRAME_GATING = True
REINIT_INFLATION = 10.0
REJECTION_KINDS = ("nonfinite", "out_of_range", "gated", "reinitialised")


def _covariance(name: str, M, n: int, definite: bool) -> np.ndarray:
    M = check_matrix(name, M, (n, n))
    if not np.allclose(M, M.T, atol=1e-14 * max(1.0, np.abs(M).max())):
        raise ValueError(f"{name} must be symmetric")
    lo = np.linalg.eigvalsh(M).min()
    if (definite and lo <= 0) or lo < -1e-12 * max(1.0, np.abs(M).max()):
        raise ValueError(f"{name} must be positive {'definite' if definite else 'semidefinite'}")
    return 0.5 * (M + M.T)


class AugmentedKalmanFilter:
    """Kalman filter for ``x_{k+1} = A x_k + B u_k + w_k``, ``y_k = C x_k + n_k`` (slides (17)-(18)).

    Parameters
    ----------
    A : (n, n), B : (n, 1), C : (p, n)
        Augmented model (``rhc.model.AugmentedModel``).
    Q : (n, n)
        Process-noise covariance (positive semidefinite).
    R : (p, p)
        Measurement-noise covariance (positive definite).
    x0 : (n,), optional
        Initial (prior) estimate, default zero.
    P0 : (n, n), optional
        Initial (prior) covariance, default the steady-state prior covariance.
    limits : (p,) array, optional
        Physical range ``|y_i| <= limits_i`` of each channel (default: none).
    gate : float
        Chi-square gate on each channel's normalised innovation (default ``GATE``); ``inf`` disables it.
    reinit_after : int
        Consecutive samples a channel may stay rejected before the filter re-initialises (default 8).
    initial_state : callable, optional
        ``initial_state(y) -> x`` for re-initialisation from a measurement with NaN for unusable channels
        (default: the minimum-norm ``x`` with ``C x = y`` on the usable channels).
    """

    def __init__(self, A, B, C, Q, R, x0=None, P0=None, limits=None, gate: float = GATE,
                 reinit_after: int = REINIT_AFTER, initial_state=None) -> None:
        A = np.atleast_2d(np.asarray(A, dtype=float))
        n = A.shape[0]
        self.A = check_matrix("A", A, (n, n))
        self.B = check_matrix("B", np.asarray(B, dtype=float).reshape(n, -1), (n, 1))
        C = np.atleast_2d(np.asarray(C, dtype=float))
        p = C.shape[0]
        self.C = check_matrix("C", C, (p, n))
        self.Q = _covariance("Q", Q, n, definite=False)
        self.R = _covariance("R", R, p, definite=True)
        self.n, self.p = n, p
        self._P_ss = self._steady_prior()
        S_ss = self.C @ self._P_ss @ self.C.T + self.R
        self._S_ss = 0.5 * (S_ss + S_ss.T)
        self._S_list = np.diag(self._S_ss).tolist()  # the fast path's yardstick, as plain floats
        self._K_ss = self._P_ss @ self.C.T @ np.linalg.inv(self._S_ss)
        I_KC = np.eye(n) - self._K_ss @ self.C
        self._P_post_ss = I_KC @ self._P_ss @ I_KC.T + self._K_ss @ self.R @ self._K_ss.T
        # The stationary update in one product: [nu; x_post] = M [x_prior; y] with M = [[-C, I], [I - K C, K]].
        self._M_ss = np.block([[-self.C, np.eye(p)], [I_KC, self._K_ss]])
        self._AB = np.hstack((self.A, self.B))
        # The stationary prediction is deferred to the next update (``_u_pending``), whose product then takes
        # the posterior and the input: [nu; x_post] = M_pred [x_post_prev; u; y], M_pred = M [A, B, 0; 0, 0, I].
        self._M_pred = self._M_ss @ linalg.block_diag(self._AB, np.eye(p))
        self._z = np.empty(n + p)
        self._z_pred = np.empty(n + 1 + p)
        self._w = np.empty(n + 1)
        self._kf = KalmanFilter(dim_x=n, dim_z=p, dim_u=1)
        self._kf.F, self._kf.B, self._kf.H = self.A, self.B, self.C
        self._kf.Q, self._kf.R = self.Q, self.R
        if limits is None:
            self.limits = np.full(p, np.inf)
        else:
            self.limits = np.asarray(limits, dtype=float).ravel()
            if self.limits.shape != (p,) or np.any(np.isnan(self.limits)) or np.any(self.limits <= 0):
                raise ValueError(f"limits must be {p} positive numbers (or inf), got {limits!r}")
        if not (isinstance(gate, int | float) and not isinstance(gate, bool) and gate > 0):
            raise ValueError(f"gate must be a positive chi-square threshold, got {gate!r}")
        self.gate = float(gate)
        self._limits_list = self.limits.tolist()
        if isinstance(reinit_after, bool) or not isinstance(reinit_after, int) or reinit_after < 1:
            raise ValueError(f"reinit_after must be an integer >= 1 (samples), got {reinit_after!r}")
        self.reinit_after = reinit_after
        if initial_state is not None and not callable(initial_state):
            raise TypeError("initial_state must be callable: initial_state(y) -> x")
        self._initial_state = initial_state
        self.reset(x0, P0)

    def _steady_prior(self) -> np.ndarray:
        return linalg.solve_discrete_are(self.A.T, self.C.T, self.Q, self.R)

    def reset(self, x0=None, P0=None) -> None:
        """Restart from ``x0`` (default zero) and ``P0`` (default the steady-state prior covariance).

        Counters (``skipped_updates``, ``partial_updates``, ``rejections``) start again from zero.
        """
        if x0 is None:
            x0 = np.zeros(self.n)
        else:
            x0 = check_matrix("x0", x0, np.shape(x0)).ravel()
            if x0.size != self.n:
                raise ValueError(f"x0 must have {self.n} entries (one per state), got {x0.size}")
        P0 = self._P_ss.copy() if P0 is None else _covariance("P0", P0, self.n, definite=False)
        self._kf.x = x0.reshape(self.n, 1).copy()
        self._u_pending = None
        self._kf.P = P0.copy()
        self._check_stationary()
        self.innovation = np.zeros(self.p)
        self.innovation_covariance = self.C @ P0 @ self.C.T + self.R
        self.clear_counters()
        self.last_rejected = np.zeros(self.p, dtype=bool)
        self._any_rejected = False
        self._rejected_run = np.zeros(self.p, dtype=int)
        self._since_reset = 0
        self._nu_var = np.diag(self.innovation_covariance).tolist()  # a list: the fast path works on floats

    def clear_counters(self) -> None:
        """Start ``skipped_updates``, ``partial_updates`` and ``rejections`` again from zero, the estimate, its
        covariance and the screening's state (innovation statistics, gate) kept as they are.

        For a hand-over: the filter run over the open-loop record counts for the record, not for the loop.
        """
        self.skipped_updates = 0
        self.partial_updates = 0
        self.rejections = dict.fromkeys(REJECTION_KINDS, 0)

    def _check_stationary(self) -> None:
        scale = np.abs(self._P_ss).max()
        self.stationary = bool(np.abs(self._kf.P - self._P_ss).max() <= 1e-9 * scale)
        if self.stationary:
            self._kf.K = self._K_ss

    @property
    def x(self) -> np.ndarray:
        """Current estimate (after the last ``update`` or ``predict``), shape (n,)."""
        self._materialise()
        return self._kf.x[:, 0].copy()

    @property
    def P(self) -> np.ndarray:
        """Current estimation-error covariance, shape (n, n)."""
        return self._kf.P.copy()

    def predict(self, u: float) -> None:
        """Time update with the applied input ``u`` (slides eq. (17))."""
        if type(u) is not float:  # the hot path (the controller passes floats) skips the type checks
            if isinstance(u, bool) or not isinstance(u, int | np.floating | np.integer):
                raise TypeError(f"u must be a real number (rad), got {type(u).__name__}")
            u = float(u)
        if not math.isfinite(u):
            raise ValueError(f"u must be finite (rad), got {u}")
        self._materialise()
        if self.stationary:
            # filterpy's predict_steadystate, deferred: the next update (or reading x) applies it.
            self._u_pending = u
            self._kf.P = self._P_ss
            return
        self._kf.predict(u=np.array([[u]]))
        self._check_stationary()
        self._guard(None)

    def _materialise(self) -> None:
        """Apply a deferred stationary prediction ``x = A x + B u`` (re-initialise if it overflowed)."""
        u = self._u_pending
        if u is None:
            return
        self._u_pending = None
        w = self._w
        w[:-1], w[-1] = self._kf.x[:, 0], u
        x = self._AB @ w
        self._kf.x = x[:, None]
        if not math.isfinite(x @ x):  # NaN or inf anywhere (or an overflow) makes the square sum non-finite
            self.reinitialise(None)

    def _guard(self, y) -> None:
        """Re-initialise if the estimate or its covariance is no longer finite (an overflow)."""
        if not (np.all(np.isfinite(self._kf.x)) and np.all(np.isfinite(self._kf.P))):
            self.reinitialise(y)

    def reinitialise(self, y=None) -> None:
        """Restart from the measurement ``y`` (NaN entries unusable; ``None``: zero state), inflated covariance."""
        counts = dict(self.rejections)
        skipped, partial = self.skipped_updates, self.partial_updates
        x0 = np.zeros(self.n)
        if y is not None:
            y = np.asarray(y, dtype=float)
            if self._initial_state is not None:
                x0 = np.asarray(self._initial_state(np.where(np.isfinite(y), y, 0.0)), dtype=float)
            else:
                ok = np.isfinite(y)
                if ok.any():
                    x0 = np.linalg.pinv(self.C[ok]) @ y[ok]
        if not np.all(np.isfinite(x0)):
            x0 = np.zeros(self.n)
        self.reset(x0, REINIT_INFLATION * self._P_ss)
        self.rejections, self.skipped_updates, self.partial_updates = counts, skipped, partial
        self.rejections["reinitialised"] += 1

    def _screen(self, y: np.ndarray, count: bool = True) -> np.ndarray:
        """Channels of ``y`` usable for the update (finite, in range, innovation inside the gate).

        ``count=False`` screens again a sample whose non-finite and out-of-range entries are already counted
        (after the restart it triggered).
        """
        finite = np.isfinite(y)
        in_range = finite & (np.abs(np.where(finite, y, 0.0)) <= self.limits)
        if count:
            self.rejections["nonfinite"] += int(np.sum(~finite))
            self.rejections["out_of_range"] += int(np.sum(finite & ~in_range))
        ok = in_range
        self._since_reset += 1
        # After a (re)start the prior is a guess: the gate waits until the filter has had reinit_after samples.
        if ok.any() and math.isfinite(self.gate):
            nu2 = (np.where(ok, y, 0.0) - self.C @ self._kf.x[:, 0]) ** 2
            S = self._S_ss if self.stationary else self.C @ self._kf.P @ self.C.T + self.R
            if self._since_reset > self.reinit_after:
                gated = ok & (nu2 > self.gate * np.maximum(np.diag(S), self._nu_var))
                if gated.any() and FRAME_GATING:
                    gated = ok.copy()
                self.rejections["gated"] += int(np.sum(gated))
                ok = ok & ~gated
            alpha = max(1.0 / self._since_reset, 1.0 / INNOVATION_MEMORY)
            var = np.asarray(self._nu_var)
            self._nu_var = np.where(ok, var + alpha * (nu2 - var), var).tolist()
        self.last_rejected = ~ok
        self._any_rejected = bool(self.last_rejected.any())
        self._rejected_run = np.where(ok, 0, self._rejected_run + 1)
        return ok

    def update(self, y) -> None:
        """Measurement update with ``y`` (slides eq. (18)) on the channels that pass the screening.

        NaN, out-of-range and gated entries are left out (module docstring); ``None`` means no measurement.

        Raises
        ------
        ValueError, TypeError
            If ``y`` is not ``p`` real numbers.
        """
        if y is None:
            self._materialise()
            self.skipped_updates += 1
            self.stationary = False
            self.last_rejected = np.ones(self.p, dtype=bool)
            self._any_rejected = True
            self._rejected_run += 1
            self._persistent(None)
            return
        try:
            y = np.asarray(y, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"y must be {self.p} real numbers, got {type(y).__name__}") from exc
        if y.ndim > 1 or y.size != self.p:
            raise ValueError(f"y must be a vector of {self.p} entries, got shape {y.shape}")
        y = y.ravel()
        if self._fast_update(y):
            return
        self._materialise()
        ok = self._screen(y)
        if self._persistent(y):
            ok = self._screen(y, count=False)
        if ok.all() and self.stationary:
            self._kf.update_steadystate(y.reshape(-1, 1))
            self._kf.P = self._P_post_ss
            self.innovation = self._kf.y[:, 0].copy()
            self.innovation_covariance = self._S_ss.copy()
            self._guard(y)
            return
        if ok.all():
            self._kf.update(y.reshape(-1, 1))
        elif ok.any():
            self.partial_updates += 1
            self.stationary = False
            self._kf.update(y[ok].reshape(-1, 1), R=self.R[np.ix_(ok, ok)], H=self.C[ok])
        else:
            self.skipped_updates += 1
            self.stationary = False
            return
        innov = np.full(self.p, np.nan)
        innov[ok] = self._kf.y[:, 0]
        self.innovation = innov
        self.innovation_covariance = self._kf.S
        self._guard(np.where(ok, y, np.nan))

    def _fast_update(self, y: np.ndarray) -> bool:
        """The stationary update of a clean measurement (``_screen`` and ``update_steadystate`` in one pass).

        Returns False, having changed nothing, unless the filter is stationary, its gate is open, no channel
        was rejected last time and every channel of ``y`` is finite, in range and inside the gate. (The
        estimate stays finite: it was, and the innovation of an in-range measurement is.)
        """
        if not (self.stationary and self._since_reset >= self.reinit_after and not self._any_rejected):
            return False
        # Plain floats, one channel at a time: numpy's small-array calls cost more here. The range test comes
        # first (an absurd value must not reach the product, where it would overflow) and fails for NaN too.
        for a, lim in zip(y.tolist(), self._limits_list, strict=True):
            if not abs(a) <= lim:
                return False
        n = self.n
        if self._u_pending is None:
            z = self._z
            z[:n], z[n:] = self._kf.x[:, 0], y
            z = self._M_ss @ z
        else:
            z = self._z_pred
            z[:n], z[n], z[n + 1:] = self._kf.x[:, 0], self._u_pending, y
            z = self._M_pred @ z
        p = self.p
        nu = z[:p].tolist()
        var = self._nu_var
        gate = self.gate
        for e, s, v in zip(nu, self._S_list, var, strict=True):
            if not e * e <= gate * (s if s > v else v):
                return False
        self._since_reset += 1
        self._u_pending = None
        alpha = max(1.0 / self._since_reset, 1.0 / INNOVATION_MEMORY)
        self._nu_var = [v + alpha * (e * e - v) for e, v in zip(nu, var, strict=True)]
        self._kf.x = z[p:, None]
        self._kf.P = self._P_post_ss
        self.innovation = z[:p]
        self.innovation_covariance = self._S_ss
        return True

    @property
    def gain(self) -> np.ndarray:
        """The gain ``L_k`` of the last full update (the stationary gain while ``stationary``)."""
        return (self._K_ss if self.stationary else np.asarray(self._kf.K)).copy()

    def _persistent(self, y) -> bool:
        """Re-initialise from ``y`` when a channel has been rejected ``reinit_after`` times in a row."""
        if self._rejected_run.max() < self.reinit_after:
            return False
        usable = None
        if y is not None:
            finite = np.isfinite(y)
            usable = np.where(finite & (np.abs(np.where(finite, y, 0.0)) <= self.limits), y, np.nan)
            if not np.isfinite(usable).any():
                return False
        else:
            return False
        self.reinitialise(usable)
        return True

    def run(self, y, u) -> np.ndarray:
        """Filter a record (update with ``y_k``, predict with the applied ``u_k``); return the last prior.

        For the hand-over from the open loop (``rhc.controller.RHCController.warm_start``): the filter keeps what
        the record taught it (estimate, covariance, innovation statistics), and its gate is open from the next
        sample once it has had more than ``reinit_after`` samples since its (re)start.
        """
        y = np.asarray(y, dtype=float)
        u = np.asarray(u, dtype=float).ravel()
        if y.ndim != 2 or y.shape != (u.size, self.p):
            raise ValueError(f"y must be (n, {self.p}) and u (n,), got {y.shape} and {u.shape}")
        for yk, uk in zip(y, u.tolist(), strict=True):
            self.update(yk)
            self.predict(uk)
        return self.x

    def steady_state_gain(self) -> np.ndarray:
        """Steady-state filter gain ``L = Sigma C' (C Sigma C' + R)^{-1}`` of eq. (18) from the DARE."""
        return self._K_ss.copy()

    @property
    def steady_state_prior_covariance(self) -> np.ndarray:
        """Stationary ``Sigma_{k|k-1}`` (DARE solution)."""
        return self._P_ss.copy()
