"""A virtual wave radar and deterministic sea-wave prediction (DSWP) on the simulated long-crested sea.

Geometry. In the frame of the waves (``x`` along their direction of travel) the simulated sea is
``eta(x, t) = sum_i zeta_i cos(w_i t - k_i x + eps_i)``, ``k_i = w_i^2 / g`` (deep water), and the ship's
reference point moves as ``x_s(t) = U cos(chi) t``; at the ship this is the realisation's encounter-frequency
record ``sum_i zeta_i cos(we_i t + eps_i)`` (``plant.sea.seaway``).

Observation. Every ``scan_period`` the radar samples the elevation on range cells at ranges ``r`` from
``range_min`` to ``range_max`` in steps of ``cell``, on bearings ``beta`` within +-``sector`` of the wave
direction, upwave and downwave: in a long-crested sea a cell sees the field at ``x = x_s(t) -+ r cos(beta)``.
Each sample has Gaussian noise of ``noise`` times the sea's elevation SD and is lost with a probability rising
linearly with range from ``dropout[0]`` to ``dropout[1]`` (shadowing). Downwave cells inform the components
the ship overtakes (group velocity below ``U cos(chi)``, quartering and following seas).

Reconstruction. The field over the assimilation window ``[t_n - T_a, t_n]`` is fitted by a linear wave
model on its own grid of ``n_basis`` frequencies over the spectrum's band (not the simulation's components),
``eta(x, t) = sum_m a_m cos(w_m t - k_m x) + b_m sin(w_m t - k_m x)``, with the sea spectrum as the Gaussian
prior, ``a_m, b_m ~ N(0, S(w_m) dw)``: the posterior mean and covariance
``(Phi' Phi / s^2 + P^-1)^-1`` of the coefficients (Bayesian least squares; without the prior the fit
diverges).

Prediction. Component ``m`` carries the information observed at along-wave distances from
``r_min cos(sector)`` to ``r_max`` to the ship at its group velocity relative to the ship,
``c_m = |c_g,m - U cos(chi)|`` with ``c_g = g / (2 w)``: it is known at the ship only for leads ``tau`` (from
``t_n``) with ``r_min cos(sector) / c_m - T_a <= tau <= r_max / c_m``. Inside its zone a component's predicted loads are
``Re(H_m (a_m - j b_m) exp(j (w_m - k_m V) t))`` with ``H_m`` the hull's wave-load gain (``Vessel.wave_gain``,
the same model the simulator uses); outside it contributes nothing and its prior variance to the error
variance. The forecast covers the leads at which components holding ``ZONE_SHARE`` of the roll load's variance
are inside their zones (the predictable zone of [Naaijen2014]), and reports the posterior error variance
of each load there.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

from plant.hulls.interface import wave_gain
from plant.sensors.preview_sensors import (
    ASSIMILATION_WINDOW,
    LATENCY,
    PREVIEW_SPAN,
    UPDATE_PERIOD,
    _check_nonnegative,
    _check_positive,
    _ForecastSensor,
)
from plant.units import G

RANGE = (200.0, 1000.0)
CELL = 7.5
NOISE = 0.15
DROPOUT = (0.1, 0.5)
# Frequencies of the reconstruction's wave model: their spacing repeats the field only after 2 pi / dw
# (over 300 s for case A's band), far beyond the window and the forecast. Case A, 300 s: 80 give the roll
# moment's correlation of 100 (0.953 against 0.954 over leads 0.5-15 s) at two thirds of the time; 60 give 0.93.
N_BASIS = 80
# The reconstruction's band: where the spectrum holds at least this fraction of its peak. Beyond it lie waves
# shorter than two range cells (case A's spectrum reaches 4.5 rad/s, 3 m waves), which the cells alias.
BAND_FLOOR = 0.02
# Share of the roll load's variance whose components must be inside their zones for a lead to be forecast:
# at least half of it known (the error variance each forecast states says how much).
ZONE_SHARE = 0.5
# Half-width of the scanned sector about the wave direction, upwave and downwave (rad): +-60 deg.
SECTOR = math.pi / 3
# Bearings each side of the wave direction: 1 scans 0 and +-60 deg. In a long-crested sea more bearings only
# repeat along-wave distances (case A: 5 bearings 0.954, 3 bearings 0.956 correlation, 12 % less time).
BEARINGS_PER_SIDE = 1


def _basis_band(sea) -> tuple[float, float]:
    """The frequencies where the spectrum is at least ``BAND_FLOOR`` of its peak (within ``sea.band()``)."""
    lo, hi = sea.band()
    w = np.linspace(lo, hi, 2000)
    s = sea.density(w)
    above = w[s >= BAND_FLOOR * s.max()]
    return float(above[0]), float(above[-1])


class RadarPreview(_ForecastSensor):
    """Wave-load preview from a virtual radar's elevation scans.

    The radar, its reconstruction and its predictable zone are described in the module docstring, shown below.

    Parameters
    ----------
    realisation : plant.sea.seaway.WaveRealisation
        The simulated sea (the radar samples its elevation field).
    vessel, rudder
        The hull (``plant.hulls.interface.Vessel``) and its rudder: the loads come from ``vessel.wave_gain``.
    seed : int or numpy.random.Generator
        Noise and dropout.
    range_min, range_max, cell : float
        Range cells (m): 200 to 1000 m in 7.5 m cells, on each bearing.
    noise : float
        Elevation noise SD as a fraction of the sea's elevation SD (0.15).
    dropout : (float, float)
        Probability that a cell's sample is lost at ``range_min`` and at ``range_max`` (0.1, 0.5), linear in range
        between.
    scan_period, latency, window, span : float
        Seconds between scans (and forecasts, 2.5), the forecast's latency (1), the assimilation window
        ``T_a`` (60) and the longest lead forecast from the observation time (25).
    n_basis : int
        Frequencies of the reconstruction's wave model (80).
    sector, bearings_per_side : float, int
        The scanned sector, +-``sector`` about the wave direction upwave and downwave (60 deg), on
        ``2 bearings_per_side + 1`` bearings each way (1: 0 and +-60 deg).
    """

    def __init__(self, realisation, vessel, rudder, seed=None, range_min: float = RANGE[0],
                 range_max: float = RANGE[1], cell: float = CELL, noise: float = NOISE,
                 dropout: tuple[float, float] = DROPOUT, scan_period: float = UPDATE_PERIOD,
                 latency: float = LATENCY, window: float = ASSIMILATION_WINDOW, span: float = PREVIEW_SPAN,
                 n_basis: int = N_BASIS, sector: float = SECTOR, bearings_per_side: int = BEARINGS_PER_SIDE) -> None:
        super().__init__(vessel.restoring, scan_period, latency, span)
        self.range_min = _check_nonnegative("range_min", range_min, "m")
        self.range_max = _check_positive("range_max", range_max, "m")
        if self.range_max <= self.range_min:
            raise ValueError(f"range_max ({range_max} m) must exceed range_min ({range_min} m)")
        self.cell = _check_positive("cell", cell, "m")
        self.noise = _check_positive("noise", noise, "(fraction of the elevation SD)")
        if len(dropout) != 2 or not all(0 <= float(p) < 1 for p in dropout):
            raise ValueError(f"dropout must be two probabilities in [0, 1), got {dropout}")
        self.dropout = (float(dropout[0]), float(dropout[1]))
        self.window = _check_positive("window", window, "s")
        self.sector = float(sector)
        if not (math.isfinite(self.sector) and 0 <= self.sector < math.pi / 2):
            raise ValueError(f"sector must be a half-angle in [0, pi/2) rad, got {sector}")
        self.bearings = np.linspace(-self.sector, self.sector, 2 * int(bearings_per_side) + 1)
        if int(n_basis) < 2:
            raise ValueError(f"n_basis must be at least 2, got {n_basis}")
        self.realisation = realisation
        sea, speed = realisation.sea, realisation.speed
        self.V = speed * math.cos(sea.heading)
        self._rng_seed = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self._scans: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._first_scan: int | None = None
        self.ranges = np.arange(self.range_min, self.range_max + 1e-9, self.cell)
        frac = (self.ranges - self.range_min) / (self.range_max - self.range_min)
        self._p_lost = self.dropout[0] + (self.dropout[1] - self.dropout[0]) * frac
        self._sigma_eta = math.sqrt(realisation.variance)
        self._k_true = realisation.omega**2 / G
        # The reconstruction's wave model and its spectral prior.
        lo, hi = _basis_band(sea)
        dw = (hi - lo) / int(n_basis)
        self.omega = lo + dw * (np.arange(int(n_basis)) + 0.5)
        self.k = self.omega**2 / G
        self.prior = np.repeat(sea.density(self.omega) * dw, 2)  # [a_m, b_m] interleaved
        self.gain = wave_gain(vessel, rudder, speed, sea.heading, self.omega) / self.restoring
        self.omega_ship = self.omega - self.k * self.V
        rel = np.abs(G / (2.0 * self.omega) - self.V)
        near = self.range_min * math.cos(self.sector)
        with np.errstate(divide="ignore"):
            self.zone_start = np.where(rel > 0, near / rel - self.window, np.inf)
            self.zone_end = np.where(rel > 0, self.range_max / rel, -np.inf)
        # The predictable zone: the leads at which components holding ZONE_SHARE of the roll load's variance
        # are inside their own zones.
        share = np.abs(self.gain[1]) ** 2 * self.prior[::2]
        inside = self._inside(self._offsets)
        known = (inside @ share) / share.sum()
        ok = self._offsets[known >= ZONE_SHARE]
        self.known_share = known
        self.zone = (float(ok[0]), float(ok[-1])) if ok.size else (math.inf, -math.inf)
        self._noise_var = (self.noise * self._sigma_eta) ** 2
        # Along-wave offsets of the cells: each bearing's ranges, upwave and downwave.
        along = np.concatenate([self.ranges * math.cos(b) for b in self.bearings])
        self._cells = np.concatenate([-along, along])
        self._true_cells = np.exp(-1j * np.outer(self._cells, self._k_true))
        self._basis_cells = np.exp(-1j * np.outer(self._cells, self.k))
        self._p_lost = np.tile(self._p_lost, 2 * self.bearings.size)

    def coverage(self, horizon: float) -> str:
        """One sentence on the leads this radar forecasts (``zone``) and, where that misses the first
        ``horizon`` seconds, why: the wave groups of the component carrying the most roll load travel at
        ``c_m = |g / (2 w) - U cos(chi)|`` relative to the ship, so what is seen ``r_min cos(sector)`` to
        ``r_max`` away reaches the ship ``r / c_m`` later (module docstring)."""
        lo, hi = self.zone
        if lo <= min(horizon, self.span) and hi >= 0:
            return (f"forecasts leads {lo:.3g}-{min(hi, self.span):.3g} s (components holding "
                    f"{ZONE_SHARE:.0%} of the roll load's variance seen)")
        share = np.abs(self.gain[1]) ** 2 * self.prior[::2]
        m = int(np.argmax(share))
        c = abs(G / (2.0 * self.omega[m]) - self.V)
        near, far = self.range_min * math.cos(self.sector), self.range_max
        cg = G / (2.0 * self.omega[m])
        later = f" (only {lo:.3g}-{hi:.3g} s)" if hi >= lo else ""
        where = (f"forecasts no lead from 0 to {min(horizon, self.span):g} s{later}: the wave groups of period "
                 f"{2 * math.pi / self.omega[m]:.3g} s, which carry most of the roll load, travel at {cg:.3g} m/s "
                 f"and the ship at {self.V:.3g} m/s along the wave direction "
                 f"({'the ship overtakes them' if self.V > cg else 'they close on the ship'} at {c:.3g} m/s)")
        if c < 1e-9:
            return where + ", so what the radar sees never reaches the ship"
        return (where + f", so what the radar sees {near:.0f}-{far:.0f} m away reaches the ship "
                f"{near / c - self.window:.0f}-{far / c:.0f} s after it is seen (following and quartering seas "
                "at a speed near the waves' group speed); a wave preview needs a sea from ahead or abeam")

    def _scan(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """Scan ``j`` at ``t = j * scan_period``: the information ``Phi' Phi / s^2`` and ``Phi' eta / s^2`` of
        the cells not lost. Scans are drawn in order of ``j`` from the first one asked for, so any query order
        gives the same samples."""
        if j not in self._scans:
            if self._first_scan is not None and j <= max(self._scans):
                raise ValueError(f"scan {j} is older than the radar keeps ({min(self._scans)} on): it runs "
                                 "forward in time")
            start = j if self._first_scan is None else max(self._scans) + 1
            self._first_scan = start if self._first_scan is None else self._first_scan
            r = self.realisation
            for i in range(start, j + 1):
                t = i * self.update_period
                # x = V t + c: the cells' phase factors exp(-j k c) are fixed, only exp(j (w - k V) t) moves.
                eta = np.real(self._true_cells @ (r.complex_amplitude * np.exp(1j * r.omega_e * t)))
                eta = eta + self._rng_seed.normal(0.0, self.noise * self._sigma_eta, eta.size)
                seen = self._rng_seed.uniform(size=eta.size) >= self._p_lost
                e = self._basis_cells[seen] * np.exp(1j * self.omega_ship * t)
                Phi = np.empty((e.shape[0], 2 * self.omega.size))
                Phi[:, 0::2], Phi[:, 1::2] = np.real(e), np.imag(e)
                self._scans[i] = (Phi.T @ Phi / self._noise_var, Phi.T @ eta[seen] / self._noise_var)
                # A window and a few scans more: a late forecast is asked for up to three scans back.
                self._scans.pop(i - self._n_window - 4, None)
        return self._scans[j]

    @property
    def _n_window(self) -> int:
        return max(1, int(math.floor(self.window / self.update_period + 1e-9)))

    def _posterior(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Mean and covariance of ``[a_1, b_1, .., a_M, b_M]`` from the scans of ``[t_n - T_a, t_n]``."""
        scans = [self._scan(j) for j in range(n - self._n_window + 1, n + 1)]
        info = sum(s[0] for s in scans) + np.diag(1.0 / self.prior)
        chol = linalg.cho_factor(info)
        mean = linalg.cho_solve(chol, sum(s[1] for s in scans))
        return mean, linalg.cho_solve(chol, np.eye(info.shape[0]))

    def _inside(self, lead: np.ndarray) -> np.ndarray:
        """``(leads, M)``: whether component ``m`` is known at the ship at each lead from the observation time."""
        return (lead[:, None] >= self.zone_start[None, :]) & (lead[:, None] <= self.zone_end[None, :])

    def _forecast(self, n: int, t_obs: float) -> dict:
        mean, cov = self._posterior(n)
        lo, hi = self.zone
        offsets = self._offsets[(self._offsets >= lo) & (self._offsets <= min(hi, self.span))]
        t = t_obs + offsets
        inside = self._inside(offsets)
        coeff = mean[0::2] - 1j * mean[1::2]
        out = {"lead": offsets}
        e = np.exp(1j * np.outer(t, self.omega_ship))  # (leads, M)
        for i, name in ((1, "roll"), (2, "yaw")):  # the rows of wave_gain: [Y, K, N]
            # Row per lead mapping [a, b] to the load: Re(H e) for a, Im(H e) for b.
            He = self.gain[i][None, :] * e * inside
            out[name] = np.real(He @ coeff)
            rows = np.empty((offsets.size, 2 * self.omega.size))
            rows[:, 0::2], rows[:, 1::2] = np.real(He), np.imag(He)
            posterior = np.sum((rows @ cov) * rows, axis=1)
            unknown = (np.abs(self.gain[i]) ** 2 * self.prior[::2])[None, :] * ~inside
            out[name + "_variance"] = posterior + unknown.sum(axis=1)
        return out
