"""Wave preview in the receding-horizon QP: fusion with the filter's forecast and the linear term it adds.

The load model forecasts the roll load (and the yaw load, if it carries one) from its AR states,
``d^AR_j = e_d' A^j x_{k|k}``, with error variance ``v^AR_j = e_d' S_j e_d``, ``S_0`` the filter's
steady-state covariance after an update and ``S_{j+1} = A S_j A' + W``. A preview (``plant.preview.Preview``)
gives ``p_j``, the load at the middle of sample ``j`` (lead ``(j + 1/2) Ts``), with error variance ``v^P_j``.
The minimum-variance combination of the two, taken as independent, is

.. math::  \\hat d_j = d^{AR}_j + g_j (p_j - d^{AR}_j), \\qquad g_j = \\frac{v^{AR}_j}{v^{AR}_j + v^P_j},

so the filter's forecast rules near the present, where it is sharp, and the preview beyond (``g_j = 0``
where the preview has no sample; ``g_j = 1`` for a load the model has no AR state for, and for a preview
that states no variance). The correction ``w_j = \\hat d_j - d^{AR}_j`` is a known input to the hull,
``x_{k+j+1} = A x_{k+j} + B u_{k+j} + E_w w_j``, with ``E_w`` the hull's columns of the loads and zero in
the AR states (they keep forecasting the load's own evolution), so the QP (16) gains only a linear term,

.. math::  \\min_U \\tfrac12 U'HU + U'(F x_{k|k} + F_w w),

with ``F_w`` from ``rhc.qp.disturbance_gain``; the predicted heading shifts by ``G_w w`` (its output rows).
The rudder bounds do not change. The sway force, which the load model folds into its roll load, enters through
the hull's sway column with the roll load's gains ``g_j`` (near the present the filter's roll load already
holds its effect).
"""

from __future__ import annotations

import math

import numpy as np

from plant.preview import Preview
from rhc.model import MEASUREMENTS, AugmentedModel
from rhc.qp import disturbance_gain, output_prediction

# Largest load a preview may carry, as static heel (rad): 80 deg, the roll channel's measurement limit.
# Anything beyond is corrupt, not a sea.
PREVIEW_LIMIT = 1.4
PREVIEW_FAULT_KINDS = ("preview_late", "preview_malformed", "preview_nonfinite", "preview_absurd")
LOAD_NAMES = ("roll", "yaw", "sway")
# Tolerance on a preview's age against latency + update period (s): clocks quantised to the control period.
AGE_TOLERANCE = 1e-6


class PreviewFusion:
    """The preview's way into one controller's QP (module docstring).

    Parameters
    ----------
    model : AugmentedModel
        The controller's load-disturbance model, with ``load_input``: the hull's columns of the held roll,
        yaw and sway loads (``rhc.model.ship_load_model``).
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
        E = np.zeros((n, 3))
        E[:nh] = model.load_input
        self.F_w = disturbance_gain(model.A, model.B, E, Qbar, Tbar, P, N)
        self.G_w = output_prediction(model.A, E, model.C[MEASUREMENTS.index("psi")], N)[1]
        self.lead = (np.arange(N) + 0.5) * model.Ts
        # The AR forecast of each load over the horizon and its error variance (inf: no AR state).
        self.ar_rows = np.zeros((3, N, n))
        self.ar_variance = np.full((3, N), np.inf)
        first = {"roll": "d_0", "yaw": "n_0"}
        S = np.asarray(covariance, dtype=float)
        powers = [np.eye(n)]
        covs = [S]
        for _ in range(N - 1):
            powers.append(model.A @ powers[-1])
            covs.append(model.A @ covs[-1] @ model.A.T + process_noise)
        for i, name in enumerate(LOAD_NAMES):
            if first.get(name) in model.states:
                e = model.states.index(first[name])
                self.ar_rows[i] = np.array([Ak[e] for Ak in powers])
                self.ar_variance[i] = [max(float(C[e, e]), 0.0) for C in covs]
        self.has_ar = np.isfinite(self.ar_variance[:, 0])

    def fault(self, preview) -> str | None:
        """The fault kind (``PREVIEW_FAULT_KINDS``) of ``preview`` if it must be ignored, else None."""
        if not isinstance(preview, Preview):
            return "preview_malformed"
        try:
            lead = np.asarray(preview.lead, dtype=float)
            loads = [None if getattr(preview, k) is None else np.asarray(getattr(preview, k), dtype=float)
                     for k in LOAD_NAMES]
            variances = [None if getattr(preview, k + "_variance") is None
                         else np.asarray(getattr(preview, k + "_variance"), dtype=float) for k in LOAD_NAMES]
            age, latency, period = float(preview.age), float(preview.latency), float(preview.update_period)
        except (TypeError, ValueError):
            return "preview_malformed"
        m = lead.shape[0] if lead.ndim == 1 else -1
        if m < 2 or loads[0] is None or any(a is not None and a.shape != (m,) for a in loads + variances):
            return "preview_malformed"
        if not (math.isfinite(age) and math.isfinite(latency) and math.isfinite(period)) or period <= 0:
            return "preview_malformed"
        if age > latency + period + AGE_TOLERANCE:
            return "preview_late"
        values = [a for a in loads + variances if a is not None]
        if not (np.all(np.isfinite(lead)) and all(np.all(np.isfinite(a)) for a in values)):
            return "preview_nonfinite"
        if np.any(np.diff(lead) <= 0):
            return "preview_malformed"
        if any(np.max(np.abs(a)) > PREVIEW_LIMIT for a in loads if a is not None) or any(
                np.min(v) < 0 or np.max(v) > PREVIEW_LIMIT**2 for v in variances if v is not None):
            return "preview_absurd"
        return None

    def correction(self, preview: Preview, x0: np.ndarray) -> np.ndarray:
        """``w`` (``(N, 3)``: roll, yaw, sway per step): the fused loads minus the filter's forecast."""
        w = np.zeros((self.N, 3))
        g_roll = None
        for i, name in enumerate(LOAD_NAMES):
            values = getattr(preview, name)
            if values is None:
                continue
            p = np.interp(self.lead, preview.lead, values, left=np.nan, right=np.nan)
            have = np.isfinite(p)
            if not np.any(have):
                continue
            var = getattr(preview, name + "_variance")
            v_p = np.zeros(self.N) if var is None else np.interp(self.lead, preview.lead, var)
            if name == "sway":
                g = g_roll if g_roll is not None else np.ones(self.N)
                w[have, i] = (g * p)[have]
                continue
            if self.has_ar[i]:
                ar = self.ar_rows[i] @ x0
                v_ar = self.ar_variance[i]
                total = v_ar + v_p
                g = np.divide(v_ar, total, out=np.ones(self.N), where=total > 0)
                w[have, i] = (g * (p - ar))[have]
            else:
                g = np.ones(self.N)
                w[have, i] = p[have]
            g = np.where(have, g, 0.0)
            if name == "roll":
                g_roll = g
        return w
