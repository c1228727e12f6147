"""The wave-load preview a controller receives from a wave radar / deterministic sea-wave prediction.

A preview is a forecast of the wave loads on the hull over the coming seconds, issued every
``update_period`` from observations that are ``latency`` old when it arrives (deterministic sea-wave prediction
[Naaijen2014]).
``Preview`` holds the leads (s after the present measurement) and the predicted loads as the controller's
load model scales them,

.. math::  d = K_w / (\\rho g \\nabla GM), \\qquad n = N_w / (\\rho g \\nabla GM),

(rad of equivalent static heel), their error
variances if the sensor knows them, and its age. ``rhc.controller.RHCController.step(preview=...)`` takes it;
``plant.sensors.preview_sensors`` and ``plant.sensors.wave_radar`` make it from the simulated sea. This module holds
only the record, so that a control loop importing ``rhc`` loads no simulation code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PREVIEW_KINDS = ("none", "surrogate", "radar", "exact")


@dataclass(frozen=True)
class Preview:
    """A forecast of the wave loads, relative to the present sample.

    Leads, ages and the controller's use of them are described in the module docstring, shown below.

    Attributes
    ----------
    lead : ndarray (m,)
        Seconds after the present measurement, increasing.
    roll : ndarray (m,)
        Roll moment ``K_w / (rho g disp GM)`` (rad) at each lead.
    yaw : ndarray (m,) or None
        Yaw moment ``N_w / (rho g disp GM)`` (rad), if the sensor gives it.
    roll_variance, yaw_variance : ndarray (m,) or None
        Error variance of each (rad^2); None: the sensor does not know it.
    age : float
        Seconds from the newest observation behind the forecast to the present sample (default 0).
    latency : float
        The sensor's stated latency (s, default 0): a forecast is at least this old when it arrives.
    update_period : float
        Seconds between the sensor's forecasts (default 0.25 s, the control period). A preview older than
        ``latency + update_period`` is late. A preview is immutable (frozen).
    """

    lead: np.ndarray
    roll: np.ndarray
    yaw: np.ndarray | None = None
    roll_variance: np.ndarray | None = None
    yaw_variance: np.ndarray | None = None
    age: float = 0.0
    latency: float = 0.0
    update_period: float = 0.25
