"""Sea states and their random realisations as seen from a moving ship (slides eq. (4), (6)-(8)).

A ``SeaState`` is a long-crested sea: spectrum, significant height, period and the heading ``chi`` of
the ship relative to the waves, measured from the stern (0 following, 45 quartering, 90 beam, 135 bow,
180 head), as on the slides. The encounter frequency of a wave of frequency ``w`` for a ship at speed
``U`` is (slides eq. (4), thesis eq. 3.19)

.. math::  \\omega_e = \\omega - \\frac{\\omega^2 U}{g} \\cos\\chi,

signed, and small or negative in following and quartering seas.

A ``WaveRealisation`` samples the spectrum in *absolute* frequency: ``n`` bins of
equal width ``dw`` over the band holding all but 1e-3 of the variance, one component per bin at a
uniformly jittered frequency (so the record does not repeat, unlike a regular grid that repeats after
``2 pi / dw``), amplitude ``zeta_i = sqrt(2 S(w_i) dw)`` and an independent uniform phase ``eps_i``
(slides eq. (7)-(8), thesis eq. 3.3). The elevation at the ship's reference point is
``zeta(t) = sum_i zeta_i cos(we_i t + eps_i)``, and any linear response with complex gain ``H_i`` per
component is ``Re sum_i H_i zeta_i exp(j (we_i t + eps_i))``. Working in absolute frequency keeps the
variance exact and avoids the singularity of ``S(we)`` where ``d we / d w = 0`` in quartering seas.

Sources: the thesis [Macovez2008], the slides [DeDona2004], the ITTC spectrum [ITTC1978], JONSWAP [Hasselmann1973].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.sea.spectra import ITTC_TP_OVER_T1, ittc_spectrum, jonswap_spectrum
from plant.units import DEG, G

SPECTRUM_KINDS = ("ittc", "jonswap")


def encounter_frequency(omega, speed: float, heading: float) -> np.ndarray:
    """Signed encounter frequency ``we = w - w^2 U cos(chi) / g`` (equation (4) of the slides [DeDona2004]).

    Parameters
    ----------
    omega : array_like
        Absolute wave frequency (rad/s).
    speed : float
        Ship speed ``U`` (m/s, >= 0).
    heading : float
        ``chi`` (rad), from the stern: 0 following, pi/2 beam, pi head.
    """
    speed, heading = float(speed), float(heading)
    if not (math.isfinite(speed) and speed >= 0):
        raise ValueError(f"speed must be >= 0 and finite, got {speed}")
    if not math.isfinite(heading):
        raise ValueError(f"heading must be finite, got {heading}")
    w = np.asarray(omega, dtype=float)
    return w - w**2 * speed * math.cos(heading) / G


def check_heading(heading: float) -> float:
    """Validate a heading in radians, ``0 <= chi < 2 pi``; returns it as float."""
    heading = float(heading)
    if not (math.isfinite(heading) and 0.0 <= heading < 2.0 * math.pi):
        raise ValueError(f"heading must lie in [0, 360) deg, got {heading / DEG:.6g} deg")
    return heading


@dataclass(frozen=True)
class SeaState:
    """A long-crested sea state relative to the ship.

    Parameters
    ----------
    hs : float
        Significant wave height (m, >= 0).
    t1 : float
        Mean period ``T1 = 2 pi m0/m1`` (s, > 0). For JONSWAP the peak period is ``tp`` if given, else
        ``1.2958 t1`` (the ITTC peak period).
    heading : float
        ``chi`` (rad) in [0, 2 pi), from the stern (0 following, pi/2 beam, pi head). Headings in
        (pi, 2 pi) are waves from starboard; the loads use the port/starboard symmetry of the hull.
    spectrum : {"ittc", "jonswap"}
    gamma : float
        JONSWAP peak enhancement (ignored for ITTC).
    tp : float or None
        JONSWAP peak period (s); default from ``t1``.
    """

    hs: float
    t1: float
    heading: float
    spectrum: str = "ittc"
    gamma: float = 3.3
    tp: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.hs) and self.hs >= 0):
            raise ValueError(f"hs must be >= 0 and finite, got {self.hs}")
        if not (math.isfinite(self.t1) and self.t1 > 0):
            raise ValueError(f"t1 must be positive and finite, got {self.t1}")
        check_heading(self.heading)
        if self.spectrum not in SPECTRUM_KINDS:
            raise ValueError(f"spectrum must be one of {SPECTRUM_KINDS}, got {self.spectrum!r}")
        if self.tp is not None and not (math.isfinite(self.tp) and self.tp > 0):
            raise ValueError(f"tp must be positive, got {self.tp}")
        if not (math.isfinite(self.gamma) and self.gamma >= 1.0):
            raise ValueError(f"gamma (JONSWAP peak enhancement) must be >= 1 and finite, got {self.gamma}")

    def density(self, omega) -> np.ndarray:
        """Elevation spectrum ``S(w)`` (m^2 s/rad) at absolute frequencies ``omega``."""
        if self.spectrum == "ittc":
            return ittc_spectrum(omega, self.hs, self.t1)
        tp = self.tp if self.tp is not None else ITTC_TP_OVER_T1 * self.t1
        return jonswap_spectrum(omega, self.hs, tp, self.gamma)

    def band(self, fraction_out: float = 1e-3) -> tuple[float, float]:
        """Frequency band ``[w_lo, w_hi]`` outside which lies ``fraction_out`` of the variance (0 < f < 1); for
        a calm sea (no variance) 0.1-3 rad/s, the band of ship-relevant waves."""
        if not (isinstance(fraction_out, int | float) and 0 < fraction_out < 1):
            raise ValueError(f"fraction_out must be a fraction in (0, 1), got {fraction_out!r}")
        w = np.linspace(1e-3, 12.0, 24000)
        s = self.density(w)
        if not np.any(s > 0):
            return 0.1, 3.0
        c = np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(w))))
        c /= c[-1]
        lo = float(np.interp(0.5 * fraction_out, c, w))
        hi = float(np.interp(1.0 - 0.5 * fraction_out, c, w))
        return lo, hi


def harmonic_sum(t, omega, coeffs) -> np.ndarray:
    """``Re sum_i coeffs[..., i] exp(j omega_i t)`` for every time in ``t``.

    On a uniform time grid the phase factors are split as ``exp(j w (t0_b + tau_k))`` into a few
    hundred block starts and block offsets, so the cost is two small complex exponentials and one matrix
    product instead of ``len(t) * n`` cosines. Other time vectors are evaluated directly.

    Returns an array of shape ``coeffs.shape[:-1] + t.shape``.
    """
    t = np.asarray(t, dtype=float)
    omega = np.asarray(omega, dtype=float)
    c = np.asarray(coeffs, dtype=complex)
    lead = c.shape[:-1]
    c2 = c.reshape(-1, c.shape[-1])
    flat = t.ravel()
    n_t = flat.size
    uniform = n_t > 64 and np.allclose(np.diff(flat), flat[1] - flat[0], rtol=1e-9, atol=1e-12)
    if uniform:
        k = int(math.ceil(math.sqrt(n_t)))
        n_blocks = int(math.ceil(n_t / k))
        dt = flat[1] - flat[0]
        starts = flat[0] + dt * k * np.arange(n_blocks)
        offsets = dt * np.arange(k)
        outer = c2[:, None, :] * np.exp(1j * np.outer(starts, omega))[None, :, :]
        inner = np.exp(1j * np.outer(omega, offsets))
        out = np.real(outer @ inner).reshape(c2.shape[0], -1)[:, :n_t]
    else:
        out = np.empty((c2.shape[0], n_t))
        chunk = max(1, 2_000_000 // max(1, omega.size))
        for s in range(0, n_t, chunk):
            e = np.exp(1j * np.outer(omega, flat[s : s + chunk]))
            out[:, s : s + chunk] = np.real(c2 @ e)
    return out.reshape(lead + t.shape)


@dataclass(frozen=True)
class WaveRealisation:
    """One random realisation of a sea state for a ship at a given speed (equations (7)-(8) of the slides [DeDona2004]).

    Build it with ``WaveRealisation.sample(sea, speed, seed)``. Arrays are per component ``i``:
    absolute frequency ``omega``, signed encounter frequency ``omega_e``, amplitude ``amplitude``
    (m), phase ``phase`` (rad) and bin width ``d_omega``.
    """

    sea: SeaState
    speed: float
    omega: np.ndarray
    omega_e: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    d_omega: float

    @classmethod
    def sample(cls, sea: SeaState, speed: float, seed=None, n_components: int = 1000) -> WaveRealisation:
        """Sample a realisation.

        Parameters
        ----------
        sea : SeaState
        speed : float
            Ship speed (m/s, >= 0).
        seed : int, numpy.random.Generator or None
            Source of randomness; the same seed gives the same realisation.
        n_components : int
            Number of components (>= 1000 by default; at least 1).
        """
        if not isinstance(sea, SeaState):
            raise ValueError("sea must be a SeaState")
        if not (math.isfinite(speed) and speed >= 0):
            raise ValueError(f"speed must be >= 0 and finite, got {speed}")
        if int(n_components) < 1:
            raise ValueError(f"n_components must be >= 1, got {n_components}")
        n = int(n_components)
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        lo, hi = sea.band()
        dw = (hi - lo) / n
        omega = lo + dw * (np.arange(n) + rng.uniform(0.0, 1.0, n))
        amplitude = np.sqrt(2.0 * sea.density(omega) * dw)
        phase = rng.uniform(-math.pi, math.pi, n)
        omega_e = encounter_frequency(omega, speed, sea.heading)
        return cls(sea, float(speed), omega, omega_e, amplitude, phase, dw)

    @property
    def variance(self) -> float:
        """Variance of the sampled elevation, ``sum zeta_i^2 / 2`` (m^2)."""
        return float(0.5 * np.sum(self.amplitude**2))

    @property
    def complex_amplitude(self) -> np.ndarray:
        """``zeta_i exp(j eps_i)`` per component."""
        return self.amplitude * np.exp(1j * self.phase)

    def elevation(self, t) -> np.ndarray:
        """Wave elevation (m) at the ship's reference point at times ``t`` (s), vectorised."""
        return harmonic_sum(t, self.omega_e, self.complex_amplitude)

    def response(self, t, gain) -> np.ndarray:
        """Linear response ``Re sum_i gain[..., i] zeta_i exp(j (we_i t + eps_i))`` at times ``t``.

        ``gain`` has shape ``(..., n_components)``: the complex response per metre of wave amplitude of
        each component (e.g. a force RAO at the component's frequency).
        """
        gain = np.asarray(gain, dtype=complex)
        if gain.shape[-1] != self.omega.size:
            raise ValueError(f"gain must have last dimension {self.omega.size}, got {gain.shape}")
        return harmonic_sum(t, self.omega_e, gain * self.complex_amplitude)
