"""Linear wave-induced motion of the hull: roll response operator, roll spectrum, output disturbance.

Through the linearised hull (``plant.linearize``) with the wave loads ``[Y, K, N]`` as inputs,
``x' = A x + M^{-1} [Y, K, N]`` over ``x = [v, p, r, phi, psi]``, the roll response to a regular wave of
frequency ``w`` met at encounter frequency ``we`` (slides eq. (4)) is

.. math::  \\frac{\\phi}{\\zeta}(\\omega) = C_\\phi (j\\omega_e I - A)^{-1} M^{-1} F(\\omega),

the *roll response operator* (slides "RO Mag", fig. on page 19). Its squared magnitude times the sea
spectrum gives the roll spectrum in the absolute-frequency domain, whose integral is the open-loop roll
variance; mapping each frequency to ``|we|`` (folding the branches of quartering seas, with the Jacobian
``|d we / d w|``) gives the encounter-domain roll spectrum the shaping filter of slides eq. (3) fits.

The same operator, applied component by component to a ``WaveRealisation``, gives the wave-induced roll
angle and rate used as an output disturbance in *motion superposition* (slides eq. (7)-(9)).
"""

from __future__ import annotations

import numpy as np

from plant.linearize import linear_matrices
from plant.rudder import Rudder
from plant.seaway import SeaState, WaveRealisation, encounter_frequency
from plant.vessel import NavalVessel
from plant.wave_loads import ForceRAO, load_force_rao


def _load_to_state(vessel: NavalVessel, rudder: Rudder, speed: float) -> tuple[np.ndarray, np.ndarray]:
    A, _ = linear_matrices(vessel, rudder, speed)
    Bf = np.zeros((5, 3))
    Bf[:3, :] = vessel.mass_matrix_inverse
    return A, Bf


def motion_gain(vessel: NavalVessel, rudder: Rudder, speed: float, heading: float, omega,
                rao: ForceRAO | None = None) -> np.ndarray:
    """Complex motion per metre of wave amplitude, rows ``[v, p, r, phi, psi]``, one column per ``omega``."""
    rao = rao or load_force_rao()
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    A, Bf = _load_to_state(vessel, rudder, speed)
    we = encounter_frequency(w, speed, heading)
    F = rao.gain(speed, heading, w)
    eye = np.eye(5)
    out = np.empty((5, w.size), dtype=complex)
    for k in range(w.size):
        out[:, k] = np.linalg.solve(1j * we[k] * eye - A, Bf @ F[:, k])
    return out


def roll_response_operator(vessel: NavalVessel, rudder: Rudder, speed: float, heading: float, omega,
                           rao: ForceRAO | None = None) -> np.ndarray:
    """``|phi / zeta|`` (rad/m) at absolute wave frequencies ``omega`` (the slides' "RO Mag")."""
    return np.abs(motion_gain(vessel, rudder, speed, heading, omega, rao)[3])


def roll_variance(vessel: NavalVessel, rudder: Rudder, speed: float, sea: SeaState,
                  n: int = 4000, rao: ForceRAO | None = None) -> float:
    """Open-loop linear roll variance ``int S(w) |phi/zeta(w)|^2 dw`` (rad^2)."""
    lo, hi = sea.band(1e-7)
    w = np.linspace(lo, hi, n)
    ro = roll_response_operator(vessel, rudder, speed, sea.heading, w, rao)
    return float(np.trapezoid(sea.density(w) * ro**2, w))


def encounter_roll_spectrum(vessel: NavalVessel, rudder: Rudder, speed: float, sea: SeaState,
                            omega_e_grid=None, n: int = 20000,
                            rao: ForceRAO | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Roll spectrum over ``|we|`` (rad^2 s/rad), branches folded; returns ``(grid, S_phiphi)``.

    The roll variance density ``S(w) |RO(w)|^2 dw`` is accumulated into bins of ``|we|``, which is the
    Jacobian-weighted sum over every ``w`` mapping to the same ``|we|`` without dividing by a vanishing
    ``d we / d w``. The integral over the grid equals ``roll_variance`` up to binning.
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


def roll_disturbance(realisation: WaveRealisation, t, vessel: NavalVessel | None = None,
                     rudder: Rudder | None = None, rao: ForceRAO | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Wave-induced roll angle and rate ``(phi_w(t), p_w(t))`` for motion superposition (rad, rad/s)."""
    vessel = vessel or NavalVessel()
    rudder = rudder or Rudder()
    g = motion_gain(vessel, rudder, realisation.speed, realisation.sea.heading, realisation.omega, rao)
    out = realisation.response(t, g[[3, 1]])
    return out[0], out[1]
