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

The recursion is filterpy's ``KalmanFilter`` (which uses the Joseph form of the covariance update). While
the prior covariance equals the stationary one (the DARE solution, which is also the default ``P0``) the
gain is constant, so filterpy's ``update_steadystate``/``predict_steadystate`` give the same estimate without
recomputing ``P`` and ``K`` (a quarter of the cost, which matters on the 0.25 s control step); after a partial
or skipped update the full recursion runs until ``P`` has returned to the stationary value. Here
the process noise is called ``Q`` and the measurement noise ``R``, as filterpy names them (``R_w`` and
``R_v`` on the slides). A measurement with missing (NaN) entries updates with its finite entries only;
with none it predicts only, so NaN never enters the state.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy import linalg


def _matrix(name: str, M, shape: tuple[int, int]) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{name} must be finite")
    return M


def _covariance(name: str, M, n: int, definite: bool) -> np.ndarray:
    M = _matrix(name, M, (n, n))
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
    """

    def __init__(self, A, B, C, Q, R, x0=None, P0=None) -> None:
        A = np.atleast_2d(np.asarray(A, dtype=float))
        n = A.shape[0]
        self.A = _matrix("A", A, (n, n))
        self.B = _matrix("B", np.asarray(B, dtype=float).reshape(n, -1), (n, 1))
        C = np.atleast_2d(np.asarray(C, dtype=float))
        p = C.shape[0]
        self.C = _matrix("C", C, (p, n))
        self.Q = _covariance("Q", Q, n, definite=False)
        self.R = _covariance("R", R, p, definite=True)
        self.n, self.p = n, p
        self._P_ss = self._steady_prior()
        S_ss = self.C @ self._P_ss @ self.C.T + self.R
        self._S_ss = 0.5 * (S_ss + S_ss.T)
        self._K_ss = self._P_ss @ self.C.T @ np.linalg.inv(self._S_ss)
        I_KC = np.eye(n) - self._K_ss @ self.C
        self._P_post_ss = I_KC @ self._P_ss @ I_KC.T + self._K_ss @ self.R @ self._K_ss.T
        self._kf = KalmanFilter(dim_x=n, dim_z=p, dim_u=1)
        self._kf.F, self._kf.B, self._kf.H = self.A, self.B, self.C
        self._kf.Q, self._kf.R = self.Q, self.R
        self.skipped_updates = 0
        self.partial_updates = 0
        self.reset(x0, P0)

    def _steady_prior(self) -> np.ndarray:
        return linalg.solve_discrete_are(self.A.T, self.C.T, self.Q, self.R)

    def reset(self, x0=None, P0=None) -> None:
        """Restart from ``x0`` (default zero) and ``P0`` (default the steady-state prior covariance)."""
        x0 = np.zeros(self.n) if x0 is None else _matrix("x0", np.reshape(x0, (self.n, 1)), (self.n, 1)).ravel()
        P0 = self._P_ss.copy() if P0 is None else _covariance("P0", P0, self.n, definite=False)
        self._kf.x = x0.reshape(self.n, 1).copy()
        self._kf.P = P0.copy()
        self._check_stationary()
        self.innovation = np.zeros(self.p)
        self.innovation_covariance = self.C @ P0 @ self.C.T + self.R
        self.skipped_updates = 0
        self.partial_updates = 0

    def _check_stationary(self) -> None:
        scale = np.abs(self._P_ss).max()
        self.stationary = bool(np.abs(self._kf.P - self._P_ss).max() <= 1e-9 * scale)
        if self.stationary:
            self._kf.K = self._K_ss

    @property
    def x(self) -> np.ndarray:
        """Current estimate (after the last ``update`` or ``predict``), shape (n,)."""
        return self._kf.x[:, 0].copy()

    @property
    def P(self) -> np.ndarray:
        """Current estimation-error covariance, shape (n, n)."""
        return self._kf.P.copy()

    def predict(self, u: float) -> None:
        """Time update with the applied input ``u`` (slides eq. (17))."""
        u = float(u)
        if not np.isfinite(u):
            raise ValueError(f"u must be finite, got {u}")
        if self.stationary:
            self._kf.predict_steadystate(u=np.array([[u]]))
            self._kf.P = self._P_ss
        else:
            self._kf.predict(u=np.array([[u]]))
            self._check_stationary()

    def update(self, y) -> None:
        """Measurement update with ``y`` (slides eq. (18)); NaN entries are left out of the update.

        Raises
        ------
        ValueError
            If ``y`` does not have ``p`` entries.
        """
        if y is None:
            self.skipped_updates += 1
            self.stationary = False
            return
        y = np.asarray(y, dtype=float).ravel()
        if y.size != self.p:
            raise ValueError(f"y must have {self.p} entries, got {y.size}")
        ok = np.isfinite(y)
        if ok.all() and self.stationary:
            self._kf.update_steadystate(y.reshape(-1, 1))
            self._kf.P = self._P_post_ss
            self.innovation = self._kf.y[:, 0].copy()
            self.innovation_covariance = self._S_ss.copy()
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

    def steady_state_gain(self) -> np.ndarray:
        """Steady-state filter gain ``L = Sigma C' (C Sigma C' + R)^{-1}`` of eq. (18) from the DARE."""
        return self._K_ss.copy()

    @property
    def steady_state_prior_covariance(self) -> np.ndarray:
        """Stationary ``Sigma_{k|k-1}`` (DARE solution)."""
        return self._P_ss.copy()
