"""Linear wave-induced motion of the hull: roll response operator, roll spectrum, output disturbance.

Through the linearised hull (``plant.hulls.linearize``, any hull) with the wave loads ``[Y, K, N]`` as inputs,
``x' = A x + E [Y, K, N]`` over ``x = [v, p, r, phi, psi]``, the roll response to a regular wave of
frequency ``w`` met at encounter frequency ``we`` (slides eq. (4)) is

.. math::  \\frac{\\phi}{\\zeta}(\\omega) = C_\\phi (j\\omega_e I - A)^{-1} E F(\\omega),

the *roll response operator* (slides "RO Mag", fig. on page 19). Its squared magnitude times the sea
spectrum gives the roll spectrum in the absolute-frequency domain, whose integral is the open-loop roll
variance; mapping each frequency to ``|we|`` (folding the branches of quartering seas, with the Jacobian
``|d we / d w|``) gives the encounter-domain roll spectrum the shaping filter of slides eq. (3) fits.

The same operator, applied component by component to a ``WaveRealisation``, gives the wave-induced roll
angle and rate used as an output disturbance in *motion superposition* (slides eq. (7)-(9)).

Sources: the slides [DeDona2004].
"""

from __future__ import annotations

import numpy as np

from plant.hulls.interface import Vessel, wave_gain
from plant.hulls.linearize import lateral_model
from plant.sea.seaway import SeaState, WaveRealisation, encounter_frequency
from plant.sea.wave_loads import ForceRAO


def motion_gain(vessel: Vessel, rudder, speed: float, heading: float, omega,
                rao: ForceRAO | None = None) -> np.ndarray:
    """Complex motion per metre of wave amplitude, rows ``[v, p, r, phi, psi]``, one column per ``omega``.

    The loads are the hull's own (``Vessel.wave_gain``), or those of the force RAO table ``rao`` if given.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    A, _, Bf = lateral_model(vessel, rudder, speed)
    we = encounter_frequency(w, speed, heading)
    F = rao.gain(speed, heading, w) if rao is not None else wave_gain(vessel, rudder, speed, heading, w)
    eye = np.eye(5)
    out = np.empty((5, w.size), dtype=complex)
    for k in range(w.size):
        out[:, k] = np.linalg.solve(1j * we[k] * eye - A, Bf @ F[:, k])
    return out


def roll_response_operator(vessel: Vessel, rudder, speed: float, heading: float, omega,
                           rao: ForceRAO | None = None) -> np.ndarray:
    """``|phi / zeta|`` (rad/m) at absolute wave frequencies ``omega`` (the slides' "RO Mag")."""
    return np.abs(motion_gain(vessel, rudder, speed, heading, omega, rao)[3])


def roll_variance(vessel: Vessel, rudder, speed: float, sea: SeaState,
                  n: int = 4000, rao: ForceRAO | None = None) -> float:
    """Open-loop linear roll variance ``int S(w) |phi/zeta(w)|^2 dw`` (rad^2)."""
    lo, hi = sea.band(1e-7)
    w = np.linspace(lo, hi, n)
    ro = roll_response_operator(vessel, rudder, speed, sea.heading, w, rao)
    return float(np.trapezoid(sea.density(w) * ro**2, w))


def encounter_roll_spectrum(vessel: Vessel, rudder, speed: float, sea: SeaState,
                            omega_e_grid=None, n: int = 20000,
                            rao: ForceRAO | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Roll spectrum over ``|we|`` (rad^2 s/rad), branches folded; returns ``(grid, S_phiphi)``.

    The roll variance density ``S(w) |RO(w)|^2 dw`` is accumulated into bins of ``|we|``, which is the
    Jacobian-weighted sum over every ``w`` mapping to the same ``|we|`` without dividing by a vanishing
    ``d we / d w``. The integral over the grid equals ``roll_variance`` up to binning. ``omega_e_grid``
    defaults to 301 points from 0 to the larger of 3 rad/s and the highest ``|we|`` of the sea's band.
    """
    lo, hi = sea.band(1e-7)
    w = np.linspace(lo, hi, n)
    dw = w[1] - w[0]
    mass = sea.density(w) * roll_response_operator(vessel, rudder, speed, sea.heading, w, rao) ** 2 * dw
    we = np.abs(encounter_frequency(w, speed, sea.heading))
    if omega_e_grid is None:
        omega_e_grid = np.linspace(0.0, max(3.0, float(we.max())), 301)
    grid = np.asarray(omega_e_grid, dtype=float)
    edges = np.concatenate(([grid[0]], 0.5 * (grid[1:] + grid[:-1]), [grid[-1]]))
    hist, _ = np.histogram(we, bins=edges, weights=mass)
    return grid, hist / np.diff(edges)


def roll_disturbance(realisation: WaveRealisation, t, vessel: Vessel | None = None,
                     rudder=None, rao: ForceRAO | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Wave-induced roll angle and rate ``(phi_w(t), p_w(t))`` for motion superposition (rad, rad/s); default
    hull the naval vessel."""
    if vessel is None:
        from plant.hulls.naval import NavalVessel

        vessel = NavalVessel()
    rudder = vessel.default_rudder() if rudder is None else rudder
    g = motion_gain(vessel, rudder, realisation.speed, realisation.sea.heading, realisation.omega, rao)
    out = realisation.response(t, g[[3, 1]])
    return out[0], out[1]
