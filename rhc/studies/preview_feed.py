"""The wave-preview sensor of a study run and the loop that hands its forecasts to the controller.

``make_preview_sensor`` builds the configured sensor (``ExperimentConfig.preview``: ``"surrogate"``,
``"radar"`` or ``"exact"``; ``plant.sensors.preview_sensors``, ``plant.sensors.wave_radar``) on a realisation's
simulated sea.
``PreviewFeed`` is the controller the simulator steps: at the sample of time ``t`` it asks the sensor for
its newest forecast and passes it to the RHC's ``step(y, preview=...)``. It keeps the forecast roll load at
``CORRELATION_LEADS`` so that a record can say how good the preview was: the correlation of the forecast at
each lead with the true roll moment at that time (``correlation``).
"""

from __future__ import annotations

import numpy as np

from plant.sensors.preview_sensors import ExactPreview, PreviewFaults, SurrogatePreview
from plant.sensors.wave_radar import RadarPreview

# Leads (s) at which a record states the preview's correlation with the true roll moment.
CORRELATION_LEADS = (1.0, 2.5, 5.0, 10.0)


def make_preview_sensor(config, loads, seed) -> object:
    """The preview sensor of ``config`` on the sea ``loads`` (``plant.sea.wave_loads.WaveLoads``), seeded by
    ``seed`` (``numpy.random.Generator`` or int); None for ``preview="none"``."""
    kind = config.preview
    restoring = config.vessel.restoring
    if kind == "none":
        return None
    if kind == "exact":
        sensor = ExactPreview(loads, restoring, update_period=config.Ts)
    elif kind == "surrogate":
        sensor = SurrogatePreview(loads, restoring, config.preview_correlation, seed,
                                  window=config.preview_window)
    else:
        lo, hi = config.preview_range
        sensor = RadarPreview(loads.realisation, config.vessel, config.rudder, seed, range_min=lo, range_max=hi,
                              noise=config.preview_noise, window=config.preview_window)
    if config.preview_faults:
        t0 = config.identification
        sensor = PreviewFaults(sensor, [(k, t0 + a, t0 + b) for k, a, b in config.preview_faults])
    return sensor


def radar_coverage(config) -> str | None:
    """``RadarPreview.coverage`` of ``config``'s radar (None for another preview) over the RHC's horizon: which
    leads it forecasts in the sea and at the speed ``config`` sails, and, where none within the horizon, why.
    The zone depends on the sea's spectrum, the speed and heading and the radar's geometry, not on the
    realisation (a seed-0 one of 200 components is drawn)."""
    if config.preview != "radar":
        return None
    from plant.sea.seaway import WaveRealisation

    sc = config.scenario
    lo, hi = config.preview_range
    sensor = RadarPreview(WaveRealisation.sample(sc.sea, sc.speed, 0, n_components=200), config.vessel,
                          config.rudder, 0, range_min=lo, range_max=hi, noise=config.preview_noise,
                          window=config.preview_window)
    return sensor.coverage(config.rhc_horizon * config.Ts)


class PreviewFeed:
    """The controller of a run with preview: ``controller.step(y, preview=sensor.preview(t))`` each sample.

    Parameters
    ----------
    controller : RHCController or ReidentifyingRHC
    sensor
        A preview sensor (``preview(t) -> Preview | None``).
    t0 : float
        Time of the first sample (s, the simulation clock).
    Ts : float
        The control period (s).
    """

    def __init__(self, controller, sensor, t0: float, Ts: float) -> None:
        self.controller, self.sensor = controller, sensor
        self.t0, self.Ts = float(t0), float(Ts)
        self.k = 0
        self.times: list[float] = []
        self.forecasts: list[np.ndarray] = []

    @property
    def telemetry(self):
        return self.controller.telemetry

    @property
    def model(self):
        """The controller's model (``AugmentedModel``)."""
        return self.controller.model

    def step(self, y, u_prev: float | None = None) -> float:
        """The controller's step with the sensor's newest forecast at this sample's time."""
        t = self.t0 + self.k * self.Ts
        self.k += 1
        preview = self.sensor.preview(t)
        self.times.append(t)
        if preview is None:
            self.forecasts.append(np.full(len(CORRELATION_LEADS), np.nan))
        else:
            lead = np.asarray(preview.lead, dtype=float)
            roll = np.asarray(preview.roll, dtype=float)
            ok = lead.ndim == 1 and roll.shape == lead.shape and lead.size >= 2
            self.forecasts.append(np.interp(CORRELATION_LEADS, lead, roll, left=np.nan, right=np.nan) if ok
                                  else np.full(len(CORRELATION_LEADS), np.nan))
        return self.controller.step(y, u_prev, None, preview)

    def correlation(self, loads, restoring: float) -> dict[float, float | None]:
        """Correlation of the forecast roll load at each of ``CORRELATION_LEADS`` with the true one
        (``loads.forces``), over the samples that had a finite forecast at that lead (None: fewer than 10)."""
        t = np.asarray(self.times)
        f = np.array(self.forecasts).reshape(len(t), len(CORRELATION_LEADS))
        out = {}
        for j, lead in enumerate(CORRELATION_LEADS):
            ok = np.isfinite(f[:, j])
            if np.count_nonzero(ok) < 10:
                out[lead] = None
                continue
            true = np.asarray(loads.forces(t[ok] + lead))[1] / restoring
            out[lead] = float(np.corrcoef(f[ok, j], true)[0, 1])
        return out
