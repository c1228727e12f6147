"""The RHC of ``rrs run`` identified on a ship's own open-loop log instead of a simulated realisation.

A ship that logged its motions and rudder with the stabiliser off (the course autopilot steering) gives the
record that step 1 of ``rhc.studies.experiment`` simulates: ``y = [p, r, phi, psi]`` (rad/s, rad/s, rad, rad)
and the rudder command ``u`` (rad), one row every control period. ``controller_from_record`` builds from it the
controller ``Realisation.controller("rhc")`` builds from a simulated one, by the same functions: the load
filters through the hull model (``fit_load_estimator``, the yaw load kept or not by ``choose_load_model``), the
RHC on them (``make_rhc``), and the hand-over where the record ends (the filter run over its last ``warm_up``
s, the last command as the previous one).

Sources: the slides [DeDona2004] (identification with the stabiliser off, then the RHC).
"""

from __future__ import annotations

import csv
import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from plant.sensors.motion import Sensors
from rhc.controller import RHCController
from rhc.studies.experiment import (
    IDENTIFICATION_MIN,
    ExperimentConfig,
    choose_load_model,
    fit_load_estimator,
    make_rhc,
)

COLUMNS = ("p", "r", "phi", "psi", "u")
# A logger's time stamps jitter by milliseconds about its period, while a dropped or doubled row moves one by a
# whole period and a logger at another rate drifts: each step must be within this fraction of Ts of Ts, and
# the whole span within half a period of one row every Ts.
CLOCK_TOLERANCE = 0.1
# A rate's RMS is at most about that of its angle's change per period divided by the period (the difference
# also carries the angle sensor's noise, so the ratio is lower in calm seas), while a rate logged in deg/s
# beside an angle in rad is 57 times it: a ratio above this is refused.
RATE_RATIO_MAX = 3.0
# A roll angle logged in degrees beside a roll rate in rad/s puts the same ratio at 1/57 of its value, at most
# 0.0175, where a roll record in rad holds it at 0.2-1 (the angle sensor's noise lowers it in calm seas, whose
# roll stays within the 2 pi that refuses larger angles as degrees): a roll ratio below this is refused. The
# heading's ratio is not bounded below: on a ship keeping its course its change is the gyro's noise, and the
# ratio can be as low as a degree's.
ROLL_RATE_RATIO_MIN = 0.05
# A rate moves with its angle's change per period (p = dphi/dt, r = dpsi/dt to first order): their correlation
# (about zero) is 0.77-0.99 for the roll in a sea that rolls the ship, within the noise of zero in one that does
# not (head and following seas, where the record is the sensors' noise), and for the heading -0.07 to 0.9.
# Columns p and phi swapped put it at -0.27 to -0.94 (phi's change is then p's second derivative, -w^2 p at the
# roll frequency), and a rate whose sign is the opposite of its angle's at minus the right sign's. A correlation
# below minus the larger of this floor and CORRELATION_NOISE_SDS standard deviations of a correlation of noise
# (1 / sqrt(n)) is refused.
CORRELATION_FLOOR = 0.15
CORRELATION_NOISE_SDS = 4.0


@dataclass(frozen=True)
class OpenLoopRecord:
    """An open-loop log: ``y`` ``(n, 4)`` ``[p, r, phi, psi]`` (NaN where a sensor dropped out) and the rudder
    commands ``command`` ``(n,)`` (rad), one row every control period."""

    y: np.ndarray
    command: np.ndarray


def read_record(path: str, Ts: float = 0.25, least: float = IDENTIFICATION_MIN) -> OpenLoopRecord:
    """The log at ``path``: a CSV whose header names the columns ``p, r, phi, psi, u`` (rad/s, rad/s, rad, rad,
    rad; a heading that wraps at 0 / 2 pi or +-pi is unwrapped from its first value; others are ignored, but a
    time column ``t`` or ``t_s``, in s, must step by ``Ts`` to within ``CLOCK_TOLERANCE`` of it and span the
    rows' count of periods to within half a period), one row per control period ``Ts`` (s, default
    ``ExperimentConfig``'s), at least ``least`` s of them (default the shortest identification
    ``ExperimentConfig`` takes); a ``ValueError`` naming the file, the row or the column that is wrong. Angles
    beyond pi/2 (u) or 2 pi (phi, psi) are refused as degrees, and so is a rate whose RMS is more than
    ``RATE_RATIO_MAX`` times that of its angle's change per period over ``Ts`` (a rate in deg/s), and a roll
    rate whose RMS is less than ``ROLL_RATE_RATIO_MIN`` times that of the roll angle's (a roll angle in
    degrees). A rate whose correlation (about zero) with its angle's change per period is below
    ``-max(CORRELATION_FLOOR, CORRELATION_NOISE_SDS / sqrt(n))`` over the ``n`` rows where both are logged is
    refused: the columns are swapped, or the rate's sign is the opposite of its angle's."""
    if not os.path.isfile(path):
        raise ValueError(f"no file {path} (a relative path starts from the current folder {os.getcwd()})")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path}: empty; want a header p,r,phi,psi,u and one row every {Ts:g} s")
    head = [h.strip() for h in rows[0]]
    missing = [c for c in COLUMNS if c not in head]
    if missing:
        raise ValueError(f"{path}: no column {', '.join(missing)} in the header {head} (want p, r, phi, psi in "
                         "rad/s and rad, u the rudder command in rad)")
    idx = [head.index(c) for c in COLUMNS]
    data = np.empty((len(rows) - 1, len(COLUMNS)))
    for i, row in enumerate(rows[1:], 2):
        try:
            data[i - 2] = [float(row[j]) if row[j].strip() else math.nan for j in idx]
        except (ValueError, IndexError):
            raise ValueError(f"{path}, line {i}: want numbers in {', '.join(COLUMNS)}, got {row}") from None
    clock = next((c for c in ("t", "t_s") if c in head), None)
    if clock is not None:
        j = head.index(clock)
        try:
            t = np.array([float(row[j]) for row in rows[1:]])
        except (ValueError, IndexError):
            raise ValueError(f"{path}: the time column {clock} must hold a number (s) on every row") from None
        steps = np.diff(t)
        off = np.flatnonzero(~(np.abs(steps - Ts) <= CLOCK_TOLERANCE * Ts))
        if off.size:
            raise ValueError(f"{path}, line {3 + off[0]}: the time column {clock} steps by {steps[off[0]]:g} s "
                             f"there; the rows must be {Ts:g} s apart (one per control period, to "
                             f"{CLOCK_TOLERANCE:.0%})")
        span, want = float(t[-1] - t[0]), (len(t) - 1) * Ts
        if not abs(span - want) <= 0.5 * Ts:
            raise ValueError(f"{path}: the time column {clock} spans {span:g} s over {len(t)} rows, where one row "
                             f"every {Ts:g} s spans {want:g} s: the log's rate is not one row per control period")
    if not np.all(np.isfinite(data[:, 4])):
        line = 2 + int(np.flatnonzero(~np.isfinite(data[:, 4]))[0])
        raise ValueError(f"{path}, line {line}: the rudder command u must be given on every row")
    if data.shape[0] * Ts < least:
        raise ValueError(f"{path}: {data.shape[0]} rows are {data.shape[0] * Ts:g} s at {Ts:g} s a row; the "
                         f"identification needs at least {least:g} s")
    beyond = [f"{name} reaches {top:.4g}" for name, top, bound in (
        ("u", np.abs(data[:, 4]).max(), math.pi / 2), ("phi", np.nanmax(np.abs(data[:, 2])), 2 * math.pi),
        ("psi", np.nanmax(np.abs(data[:, 3])), 2 * math.pi)) if top > bound]
    if beyond:
        raise ValueError(f"{path}: {', '.join(beyond)}: angles beyond pi/2 (u) or 2 pi (phi, psi) look like "
                         "degrees: give radians (a heading within one turn)")
    # A gyro's heading wraps at 0 / 2 pi (or +-pi); the filters take a continuous one, as RHCController.step does.
    logged = np.isfinite(data[:, 3])
    data[logged, 3] = np.unwrap(data[logged, 3])
    for rate, angle in ((0, 2), (1, 3)):
        change = np.diff(data[:, angle]) / Ts
        both = np.isfinite(change) & np.isfinite(data[1:, rate])
        x, d = data[1:, rate][both], change[both]
        if x.size >= 2 and np.any(d != 0):
            ratio = math.sqrt(np.mean(x**2) / np.mean(d**2))
            if ratio > RATE_RATIO_MAX:
                name = COLUMNS[rate]
                raise ValueError(f"{path}: the RMS of {name} is {ratio:.3g} times that of {COLUMNS[angle]}'s change "
                                 f"per row over {Ts:g} s (at most about 1 for a rate in rad/s beside an angle in "
                                 f"rad): {name} looks like deg/s; give rad/s")
            if rate == 0 and ratio < ROLL_RATE_RATIO_MIN:
                raise ValueError(f"{path}: the RMS of p is {ratio:.3g} times that of phi's change per row over "
                                 f"{Ts:g} s (at least {ROLL_RATE_RATIO_MIN:g} for a roll in rad beside a roll "
                                 f"rate in rad/s, 57 times less for a roll in degrees): phi looks like degrees "
                                 f"(or p is not the roll rate); give rad")
            along = float(x @ d / math.sqrt((x @ x) * (d @ d))) if ratio > 0 else 0.0
            least_along = -max(CORRELATION_FLOOR, CORRELATION_NOISE_SDS / math.sqrt(x.size))
            if along < least_along:
                name = COLUMNS[rate]
                raise ValueError(f"{path}: {name} moves against {COLUMNS[angle]}'s change per row (correlation "
                                 f"{along:.3g}, at least {least_along:.3g} over {x.size} rows): the columns "
                                 f"{name} and {COLUMNS[angle]} look swapped, or {name}'s sign is the opposite of "
                                 f"{COLUMNS[angle]}'s; give {name} = d{COLUMNS[angle]}/dt in the column {name}")
    return OpenLoopRecord(data[:, :4], data[:, 4])


def controller_from_record(config: ExperimentConfig, record: OpenLoopRecord) -> RHCController:
    """The load-model RHC of ``config`` identified on ``record`` and handed over where it ends.

    It is the controller ``Realisation(config, seed).controller("rhc")`` builds from a simulated record equal to
    this one: the same load filters, RHC and hand-over (module docstring)."""
    if config.disturbance != "load":
        raise ValueError("a record identifies the load model (disturbance='load', the default); the slides' "
                         "shaping filter is identified on a simulated realisation only")
    if config.yaw_load == "auto":
        est, _ = choose_load_model(config, fit_load_estimator(config, record, config.load_order, True),
                                   fit_load_estimator(config, record, config.load_order, False), record)
    else:
        est = fit_load_estimator(config, record, config.load_order, bool(config.yaw_load))
    logged = len(record.command) * config.Ts
    asked = config.derived_settings()["load_order"]["value"] if logged < config.identification - 1e-9 else 0
    if est.order < asked:
        warnings.warn(f"the record is {logged:g} s, shorter than the {config.identification:g} s of identification "
                      f"this hull's settings ask (ExperimentConfig.identification): its load model is AR({est.order})"
                      f" where the settings ask AR({asked}); log at least {config.identification:g} s",
                      stacklevel=2)
    ctrl = make_rhc(config, est, Sensors(config.sensor_noise).covariance)
    n = min(len(record.command), int(round(config.warm_up / config.Ts)))
    ctrl.warm_start(record.y[-n:], record.command[-n:])
    return ctrl
