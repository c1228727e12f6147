"""Wave preview in the receding-horizon QP: fusion with the filter's forecast and the linear term it adds.

The load model forecasts the roll load (and the yaw load, if it carries one) from its AR states,
``d^AR_j = e_d' A^j x_{k|k}``. Its error variance relative to the load's own variance,
``r_j = e_d' S_j e_d / sigma_AR^2`` (``S_0`` the filter's steady-state covariance after an update,
``S_{j+1} = A S_j A' + W``, ``sigma_AR^2`` the AR filter's stationary variance), rises from near 0 at the
present to 1 where the AR forecast knows nothing. A preview (``plant.preview.Preview``) gives ``p_j``, the load
at the middle of sample ``j`` (lead ``(j + 1/2) Ts``), with error variance ``v_j``. A forecast that is a
conditional mean (the surrogate and the radar are) is a shrunk observation: ``p = c z`` with ``z = M + eta``,
``c = 1 - v / sigma^2`` and ``var eta = v / c``, where ``sigma^2 = var p + v`` is the load's variance (estimated
from the preview itself, over its leads). Fusing ``z`` with the AR forecast by minimum variance (the AR error
and ``eta`` independent) gives

.. math::  \\hat d_j = d^{AR}_j + G_j (p_j / c_j - d^{AR}_j), \\qquad
           G_j = \\frac{r_j \\sigma^2}{r_j \\sigma^2 + v_j / c_j},

so the filter's forecast rules near the present, where it is sharp, and the preview beyond, where ``G_j = c_j``
and ``\\hat d_j = p_j``; an exact preview (``v = 0``, or no variance stated) replaces the AR forecast wherever it
has a sample, and ``G_j = 0`` where it has none. A load the model has no AR state for takes ``p_j`` as it is.
The correction ``w_j = \\hat d_j - d^{AR}_j`` is a known input to the hull, ``x_{k+j+1} = A x_{k+j} + B u_{k+j} +
E_w w_j``, with ``E_w`` the hull's columns of the loads and zero in the AR states (they keep forecasting the
load's own evolution), so the QP (16) gains only a linear term,

.. math::  \\min_U \\tfrac12 U'HU + U'(F x_{k|k} + F_w w),

with ``F_w`` from ``rhc.qp.disturbance_gain``; the predicted heading shifts by ``G_w w`` (its output rows).
The rudder bounds do not change. A preview carries the roll and yaw moments only: the load model's roll load
holds the sway force's effect on the roll, and a sway-force preview through the hull's sway column counted it
twice (exact preview, N = 40, seeds 0-3: case A 49.7 % with it, 50.2 % without; C 57.2 / 59.8 %).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

from plant.preview import Preview
from rhc.model import MEASUREMENTS, AugmentedModel
from rhc.qp import disturbance_gain, output_prediction

# Largest load a preview may carry, as static heel (rad): 80 deg, the roll channel's measurement limit.
# Anything beyond is corrupt, not a sea.
PREVIEW_LIMIT = 1.4
PREVIEW_FAULT_KINDS = ("preview_late", "preview_malformed", "preview_nonfinite", "preview_absurd")
LOAD_NAMES = ("roll", "yaw")
# Smallest shrinkage c = 1 - v / sigma^2 of a preview taken as an observation (a forecast that knows 5 % of the
# load's variance); below it the preview carries next to nothing and p / c would only amplify its noise.
MIN_SHRINK = 0.05
# Tolerance on a preview's age against latency + update period (s): clocks quantised to the control period.
AGE_TOLERANCE = 1e-6


class PreviewFusion:
    """The preview's way into one controller's QP (module docstring).

    Parameters
    ----------
    model : AugmentedModel
        The controller's load-disturbance model, with ``load_input``: the hull's columns of the held roll
        and yaw loads (``rhc.model.load_columns``).
    Qbar, Tbar, P : arrays
        The controller's stage and terminal weights (``rhc.cost``).
    horizon : int
    covariance : (n, n) array
        The filter's steady-state covariance after an update.
    process_noise : (n, n) array
    """

    def __init__(self, model: AugmentedModel, Qbar, Tbar, P, horizon: int, covariance, process_noise) -> None:
        if model.load_input is None:
            raise ValueError("a preview needs the hull's load columns: build the model with load_input "
                             "(AugmentedModel.build_load(..., load_input=...))")
        N, n, nh = horizon, model.n, model.hull_size
        self.N, self.Ts = N, model.Ts
        nl = len(LOAD_NAMES)
        E = np.zeros((n, nl))
        E[:nh] = model.load_input
        self.F_w = disturbance_gain(model.A, model.B, E, Qbar, Tbar, P, N)
        self.G_w = output_prediction(model.A, E, model.C[MEASUREMENTS.index("psi")], N)[1]
        self.lead = (np.arange(N) + 0.5) * model.Ts
        # The AR forecast of each load over the horizon and its error variance (inf: no AR state).
        ar_rows = np.zeros((nl, N, n))
        self.ar_variance = np.full((nl, N), np.inf)
        first = {"roll": "d_0", "yaw": "n_0"}
        S = np.asarray(covariance, dtype=float)
        powers, covs = [np.eye(n)], [S]
        for _ in range(N - 1):
            powers.append(model.A @ powers[-1])
            covs.append(model.A @ covs[-1] @ model.A.T + process_noise)
        for i, name in enumerate(LOAD_NAMES):
            if first.get(name) in model.states:
                e = model.states.index(first[name])
                ar_rows[i] = np.array([Ak[e] for Ak in powers])
                self.ar_variance[i] = [max(float(C[e, e]), 0.0) for C in covs]
        self.ar_rows = ar_rows
        self._ar = ar_rows.reshape(nl * N, n)
        self.has_ar = np.isfinite(self.ar_variance[:, 0])
        # r_j: the AR forecast's error variance over the AR filter's stationary variance (1 without AR state).
        disturbance = model.disturbance_slice
        stationary = np.diag(linalg.solve_discrete_lyapunov(model.A[disturbance, disturbance],
                                                            np.asarray(process_noise)[disturbance, disturbance]))
        self.relative_ar_variance = np.ones((nl, N))
        for i, name in enumerate(LOAD_NAMES):
            if self.has_ar[i]:
                e = model.states.index(first[name]) - disturbance.start
                self.relative_ar_variance[i] = np.clip(self.ar_variance[i] / stationary[e], 0.0, 1.0)
        self._with_ar = self.has_ar[:, None]

    def fuse(self, preview, x0: np.ndarray) -> tuple[str | None, np.ndarray | None]:
        """``(None, w)`` with ``w`` (``(N, 2)``: roll and yaw per step) the fused loads minus the filter's
        forecast from state ``x0``; or ``(kind, None)`` if ``preview`` must be ignored, ``kind`` one of
        ``PREVIEW_FAULT_KINDS``."""
        if not isinstance(preview, Preview):
            return "preview_malformed", None
        names = [k for k in LOAD_NAMES if getattr(preview, k, None) is not None]
        var_names = [k for k in names if getattr(preview, k + "_variance", None) is not None]
        try:
            # One array of the leads, the loads and their variances: a ragged preview cannot form it.
            block = np.array([preview.lead, *(getattr(preview, k) for k in names),
                              *(getattr(preview, k + "_variance") for k in var_names)], dtype=float)
            age, latency, period = float(preview.age), float(preview.latency), float(preview.update_period)
        except (TypeError, ValueError):
            return "preview_malformed", None
        if block.ndim != 2 or block.shape[1] < 2 or "roll" not in names:
            return "preview_malformed", None
        if not (math.isfinite(age) and math.isfinite(latency) and math.isfinite(period)) or period <= 0:
            return "preview_malformed", None
        if age > latency + period + AGE_TOLERANCE:
            return "preview_late", None
        if not np.isfinite(block).all():
            return "preview_nonfinite", None
        lead = block[0]
        if not (lead[1:] > lead[:-1]).all():
            return "preview_malformed", None
        nl = len(names)
        loads, variances = block[1:1 + nl], block[1 + nl:]
        if np.abs(loads).max() > PREVIEW_LIMIT or (var_names and (variances.min() < 0
                                                                   or variances.max() > PREVIEW_LIMIT**2)):
            return "preview_absurd", None
        m = lead.shape[0]
        nl = len(LOAD_NAMES)
        P, V = np.zeros((nl, m)), np.zeros((nl, m))
        present = np.zeros((nl, 1))
        for j, k in enumerate(names):
            i = LOAD_NAMES.index(k)
            P[i], present[i] = loads[j], 1.0
        for j, k in enumerate(var_names):
            V[LOAD_NAMES.index(k)] = variances[j]
        # Linear interpolation at the samples' middles (bracketing indices and weights once for every load);
        # no preview outside its leads.
        i1 = np.searchsorted(lead, self.lead)
        have = (i1 > 0) & (i1 < m)
        i1 = np.clip(i1, 1, m - 1)
        i0 = i1 - 1
        t = (self.lead - lead[i0]) / (lead[i1] - lead[i0])
        p = P[:, i0] * (1.0 - t) + P[:, i1] * t
        v = V[:, i0] * (1.0 - t) + V[:, i1] * t
        # The load's variance from the preview (var p + v over its leads), the shrinkage c and the noise of z.
        sigma2 = np.maximum((P * P).mean(axis=1) + V.mean(axis=1), 1e-300)[:, None]
        c = np.maximum(1.0 - v / sigma2, MIN_SHRINK)
        rs = self.relative_ar_variance * sigma2
        G = rs / (rs + v / c)
        gain = G / c
        w = np.where(self._with_ar, gain * p - G * (self._ar @ x0).reshape(nl, self.N), p)
        w *= present * have
        return None, w.T
