"""Quasi-adaptive receding-horizon control: the wave-load filter re-identified while the loop stays closed.

The slides identify the disturbance model once, with the stabiliser off, and would open the loop again to
re-estimate it when the sea changes ("quasi-adaptive"). Here the loop stays closed. The load model's
identification (``estimation.load_filter``: the Rauch-Tung-Striebel reconstruction of the roll load through
the hull, then the AR fit of slides eq. (5)) needs the applied commands, not an open loop, so it runs on
closed-loop records as well.

Every step ``k`` ``ReidentifyingRHC.step``:

1. lets the current ``RHCController`` compute ``u_k`` from ``y_k`` and appends ``(y_k, u_k)`` to a record of
   the last ``window`` seconds;
2. every ``every`` seconds, once the record is full, re-identifies the load filter on it and compares the
   new filter (``'``) with the one in use by two signs of a changed sea, a shifted spectral peak and a
   different intensity:

   .. math::  s = \\max\\left(\\frac{|\\ln(\\omega_p' / \\omega_p)|}{s_\\omega},\\;
              \\frac{|\\ln(\\sigma_e'^2 / \\sigma_e^2)|}{\\ln v}\\right),

   with ``omega_p`` the AR model's spectral peak (``LoadFilterEstimator.peak_frequency``) and ``sigma_e^2``
   its driving-noise variance; ``s > 1`` is a mismatch. Both are measured on roll-only AR(2) fits (the
   detector, ``DETECTOR_ORDER``), whatever loads the controller's model carries: with the yaw load in the
   same reconstruction the roll load's statistics wander more in a steady sea (3 of 12 steady half hours
   switched falsely, against 1);
3. after ``confirm`` consecutive mismatches, identifies the controller's model (with the yaw load if it has
   one) on the record and, ``APPLY_AFTER`` steps after the record ends (the check runs in a worker thread
   meanwhile), switches to a new controller on it (same weights,
   horizon, bounds, solver and heading limit): the QP's ``H``, ``F`` and terminal weight and the augmented
   filter are rebuilt, the filter is run over the last ``WARM_UP_PERIODS`` roll periods of the record (as at the first
   hand-over) and the previous command is the last one applied. The switching step is an ordinary step of
   the new controller, so its command meets both rudder bounds exactly and no fallback is involved.

The defaults were set on measurements (logs of ``s`` at every check, thresholds chosen afterwards;
``benchmarks/sea_change.py``): with a 90 s record checked every 5 s, ``s_omega = 0.3``, ``v = 1.5`` and two
confirmations, a change from A to C (seeds 0-9) was detected 11-86 s after it, median 46 s (checked every
10 s: 21-91 s, median 51 s). The margin is thin: in 12 x 1800 s of steady case-A seas (seeds 0-11) ``s``
held above 1 over two consecutive checks in two (seeds 9 and 10, the same two with checks every 10 s; largest
held ``s`` 1.14). Over 90 s a wave record has only about ten independent wave groups, and its load variance
and spectral peak wander by tens of percent in a steady sea, while A's and C's encounter peaks differ by a
factor of 1.36 (``|ln| = 0.31``). Other statistics of the same records separated the two seas less well:
the likelihood-ratio rate of the old AR model against the new one, ``ln(s2_ref / s2_new) + s2_old / s2_ref - 1``,
the AR spectrum's centroid, the loads' RMS and zero-upcrossing frequencies, and their variance (in a steady
sea the load reconstructed from a closed-loop record differs in variance from the open-loop one by a factor
of up to 2.7). ``s_omega = 0.2`` switched 7 times in one
1800 s steady run; a 150 s record detected the change only 40-150 s after it.

Sources: the slides [DeDona2004].
"""

from __future__ import annotations

import math
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor, wait

import numpy as np

from estimation.load_filter import LoadFilterEstimator
from rhc.controller import RHCController
from rhc.interface import Telemetry
from rhc.model import AugmentedModel

# The record, the interval between checks and the new filter's warm-up over the record's end (as at the
# first hand-over), in roll periods of the controller's hull (``AugmentedModel.roll_period``), rounded to 10 s,
# 5 s and 10 s: 90 s, 5 s and 60 s on the naval vessel (5.5 s), where they were set (module docstring), 460 s,
# 30 s and 320 s on the container ship (29 s).
WINDOW_PERIODS = 16
EVERY_PERIODS = 1
WARM_UP_PERIODS = 11
# The detector's AR order: the mismatch compares the spectral peak and driving noise of two roll-only fits of
# this order. AR(2) has one resonant pole pair, whose frequency is the load's peak; the controller's own model
# follows the hull (``order="auto"``, 1.5 roll periods of samples), whose many poles make its spectral peak
# wander: with it, a steady half hour of case A (seed 0) switched 25 times.
DETECTOR_ORDER = 2
# Control steps from a check's record to the step that applies its outcome (1 s at Ts = 0.25 s). The check
# runs in a worker thread meanwhile, so no control step waits for it (in-line, a check step took 53 ms and the
# switching step 144 ms, against 0.18 ms for a plain step); the fixed delay keeps runs reproducible whatever
# the thread's timing (the step that applies waits if the check is not done by then).
APPLY_AFTER = 4


class ReidentifyingRHC:
    """An ``RHCController`` on the load model that re-identifies its load filter in closed loop.

    The detector and the switch are described in the module docstring, shown below.

    Parameters
    ----------
    controller : RHCController
        The controller in use, on a load-disturbance model (``disturbance="load"``), already handed over.
    estimator : LoadFilterEstimator
        The fitted estimator its model came from (its AR coefficients and noise are the reference).
    window : float, optional
        Length of the closed-loop record that is re-identified (s); default ``WINDOW_PERIODS`` roll periods of
        the controller's hull rounded to 10 s (90 s for the naval vessel).
    every : float, optional
        Seconds between checks; default ``EVERY_PERIODS`` roll periods rounded to 5 s (5 s for the naval
        vessel).
    peak_shift : float
        ``s_omega``: the relative shift of the spectral peak that counts as a mismatch, default 0.3.
    variance_ratio : float
        ``v``: the factor on the driving-noise variance that counts as a mismatch, default 1.5.
    confirm : int
        Consecutive mismatches before a switch, default 2.

    Attributes
    ----------
    controller : RHCController
        The controller in use now.
    detector : LoadFilterEstimator
        The roll-only ``DETECTOR_ORDER`` fit the mismatch is measured against.
    switch_times : list of float
        Times (s since construction or ``reset``) at which a new model took over.
    last_mismatch : float
        ``s`` of the last check (NaN before the first).
    warm_up : float
        Seconds of the record's end a new filter is run over before it takes over: ``WARM_UP_PERIODS`` roll
        periods rounded to 10 s, at most ``window``.

    Like its controller, it is not copied nor pickled (a ``TypeError``): a copy would share the controller.
    """

    def __init__(self, controller: RHCController, estimator: LoadFilterEstimator, window: float | None = None,
                 every: float | None = None, peak_shift: float = 0.3, variance_ratio: float = 1.5,
                 confirm: int = 2) -> None:
        if not isinstance(controller, RHCController):
            raise TypeError(f"controller must be an RHCController, got {type(controller).__name__}")
        if controller.model.disturbance != "load":
            raise ValueError("controller must use the load-disturbance model (disturbance='load'): it is the one "
                             "that can be re-identified with the loop closed")
        if not isinstance(estimator, LoadFilterEstimator) or estimator.loads is None:
            raise TypeError("estimator must be a fitted LoadFilterEstimator")
        Ts = controller.Ts
        period = controller.model.roll_period
        if window is None:
            window = max(30.0, 10.0 * round(WINDOW_PERIODS * period / 10.0))
        if every is None:
            every = max(Ts, 5.0 * round(EVERY_PERIODS * period / 5.0))
        self.warm_up = min(window, max(10.0, 10.0 * round(WARM_UP_PERIODS * period / 10.0)))
        for name, value, low in (("window", window, 30.0), ("every", every, Ts)):
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= low):
                raise ValueError(f"{name} must be at least {low:g} s, got {value!r}")
        if not (isinstance(peak_shift, int | float) and math.isfinite(peak_shift) and peak_shift > 0):
            raise ValueError(f"peak_shift must be a number > 0, got {peak_shift!r}")
        if not (isinstance(variance_ratio, int | float) and math.isfinite(variance_ratio) and variance_ratio > 1):
            raise ValueError(f"variance_ratio must be a number > 1, got {variance_ratio!r}")
        if isinstance(confirm, bool) or not isinstance(confirm, int) or confirm < 1:
            raise ValueError(f"confirm must be a whole number >= 1, got {confirm!r}")
        self.controller, self.estimator = controller, estimator
        self.detector = estimator.roll_only(DETECTOR_ORDER)
        self.window_steps = int(round(window / Ts))
        self.every_steps = max(1, int(round(every / Ts)))
        self.peak_shift, self.variance_ratio, self.confirm = float(peak_shift), float(variance_ratio), confirm
        self._executor: ThreadPoolExecutor | None = None
        self._reset_record()

    def _reset_record(self) -> None:
        self._y: deque = deque(maxlen=self.window_steps)
        self._u: deque = deque(maxlen=self.window_steps)
        self.steps = 0
        self.switch_times: list[float] = []
        self.last_mismatch = math.nan
        self._over = 0
        self._retired = Telemetry()
        self._pending: tuple[int, Future] | None = None

    # The controller interface (rhc.interface.Controller) and the attributes a loop reads, of the one in use.
    @property
    def model(self) -> AugmentedModel:
        return self.controller.model

    @property
    def kalman(self):
        return self.controller.kalman

    @property
    def u_prev(self) -> float:
        return self.controller.u_prev

    @u_prev.setter
    def u_prev(self, value: float) -> None:
        self.controller.u_prev = value

    @property
    def telemetry(self) -> Telemetry:
        """The controller in use's telemetry, with fallbacks and faults counted over every model since ``reset``."""
        t, old = self.controller.telemetry, self._retired
        faults = {k: v + old.fault_counts.get(k, 0) for k, v in t.fault_counts.items()}
        return Telemetry(t.status, t.iterations, t.solve_time, t.used_fallback, t.fallback_count + old.fallback_count,
                         faults)

    def __reduce_ex__(self, protocol):
        # copy.copy, copy.deepcopy and pickle all come here; RHCController's docstring says why they may not.
        raise TypeError("a ReidentifyingRHC cannot be copied or pickled: a copy would share its controller with "
                        "the original; build another from a new RHCController")

    def reset(self, x0=None) -> None:
        """Restart the controller in use at ``x0`` and forget the record, a pending check and the switches."""
        if self._pending is not None:
            wait([self._pending[1]])
        self.controller.reset(x0)
        self._reset_record()

    def step(self, y, u_prev: float | None = None, psi_ref: float | None = None, preview=None) -> float:
        """``RHCController.step`` of the controller in use (with the wave ``preview``, if any), then the record
        and, every ``every`` s, a check."""
        u = self.controller.step(y, u_prev, psi_ref, preview)
        if u_prev is not None and self._u and math.isfinite(float(u_prev)):
            # The previous period's command was overridden: the record keeps what the rudder was given.
            u_max = self.controller.u_max
            self._u[-1] = min(max(float(u_prev), -u_max), u_max)
        row = np.full(4, np.nan) if y is None else np.asarray(y, dtype=float)
        self._y.append(row)
        self._u.append(u)
        self.steps += 1
        if self._pending is not None and self.steps >= self._pending[0]:
            due, future = self._pending
            self._pending = None
            self._apply(future, self.steps - due + APPLY_AFTER)
        if len(self._y) == self.window_steps and self.steps % self.every_steps == 0 and self._pending is None:
            if self._executor is None:
                self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="reidentify")
            y, u_rec = np.array(self._y), np.array(self._u)
            self._pending = (self.steps + APPLY_AFTER, self._executor.submit(self._evaluate, y, u_rec, self._over))
        return u

    def mismatch(self, y, u) -> tuple[float, LoadFilterEstimator]:
        """``(s, new)``: the roll-only load filter ``new`` identified on a record ``(y, u)`` and its mismatch
        ``s`` with the detector's (module docstring)."""
        ref = self.detector
        new = LoadFilterEstimator(ref.Ac, ref.Bc, ref.Ec, ref.R, order=DETECTOR_ORDER).fit(y, u)
        Ts = self.controller.Ts
        shift = abs(math.log(new.peak_frequency(Ts) / ref.peak_frequency(Ts)))
        var = abs(math.log(new.process_noise_covariance()[0, 0] / ref.process_noise_covariance()[0, 0]))
        return max(shift / self.peak_shift, var / math.log(self.variance_ratio)), new

    def _evaluate(self, y: np.ndarray, u: np.ndarray, over: int):
        """The check of a record, in the worker thread: ``(s, new, model, warm)``, the last two (the model to
        switch to, and ``(ctrl, y, u)``: its controller and the record's last ``warm_up`` s to warm its filter on)
        only when this check completes ``confirm`` mismatches; None if the record cannot be fitted (e.g. mostly
        dropouts)."""
        try:
            s, new = self.mismatch(y, u)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return None
        model = warm = None
        if s > 1.0 and new.is_stable and over + 1 >= self.confirm:
            ref, old = self.estimator, self.controller
            order = "auto" if ref.auto_order else ref.order
            model = LoadFilterEstimator(ref.Ac, ref.Bc, ref.Ec, ref.R, ref.q_ship, order=order).fit(y, u)
            if model.is_stable:
                aug = AugmentedModel.build_load(model.Ac, model.Bc, model.Ec, model.stable_A_d(), old.Ts,
                                                model.orders, old.model.load_input)
                ctrl = RHCController(aug, model.augmented_process_noise(), old.measurement_noise, old.weights,
                                     old.N, old.u_max, old.du_max / old.Ts, old.osqp_settings, old.solver,
                                     old.heading_limit, old.heading_constraint, old.heading_margin,
                                     old.iteration_budget, old.time_budget, old.command_delay)
                if old.preview_calibrated and len(u) >= 4 * old.N:
                    ctrl.calibrate_preview(y, u, model.loads)
                n = min(len(u), int(round(self.warm_up / old.Ts)))
                warm = (ctrl, y[-n:], u[-n:])
        return s, new, model, warm

    def _apply(self, future: Future, since: int) -> None:
        try:
            outcome = future.result()
        except Exception:  # noqa: BLE001 - a check that fails must not stop the loop: it counts as no check
            outcome = None
        if outcome is None:
            self._over = 0
            return
        s, new, model, warm = outcome
        self.last_mismatch = s
        self._over = self._over + 1 if s > 1.0 and new.is_stable else 0
        if warm is not None and self._over >= self.confirm:
            self.detector = new
            self._switch(model, warm, since)

    def _switch(self, new: LoadFilterEstimator, warm: tuple, since: int) -> None:
        """Hand over to the controller ``ctrl`` of ``warm = (ctrl, y, u)`` (built on ``new``; ``y, u`` the checked
        record's last ``warm_up`` s): ``RHCController.warm_start`` over them and the ``since`` steps that came
        after that record."""
        old, (ctrl, y_warm, u_warm) = self.controller, warm
        y, u = np.array(self._y)[-since:], np.array(self._u)[-since:]
        ctrl.warm_start(np.vstack([y_warm, y]), np.concatenate([u_warm, u]))
        ctrl.u_prev = old.u_prev
        ctrl.psi_ref = old.psi_ref
        t = old.telemetry
        faults = {k: v + self._retired.fault_counts.get(k, 0) for k, v in t.fault_counts.items()}
        self._retired = Telemetry(fallback_count=t.fallback_count + self._retired.fallback_count, fault_counts=faults)
        self.controller, self.estimator = ctrl, new
        self.switch_times.append(self.steps * old.Ts)
        self._over = 0
