"""Linear rudder-to-motion model of any hull at a service speed (thesis sec. 2.3, eq. 2.5-2.13).

Around straight-ahead trim at speed ``U`` the surge equation decouples to first order and the lateral states
``x = [v, p, r, phi, psi]`` obey (thesis eq. 2.6-2.9)

.. math::

    \\dot x = A x + B \\delta + E \\tau_w, \\qquad y = [p, r, \\phi, \\psi] \\quad \\text{(slides eq. (9))},

with ``delta`` the actual rudder angle and ``tau_w = [Y, K, N]`` the lateral wave loads. ``A``, ``B`` and ``E`` are
the Jacobians of the hull's own lateral right-hand side (``Vessel.lateral_rhs``, ``plant.hulls.interface``) at the trim
point, by central differences (``numerical_jacobians``): one code path for every hull. For the naval vessel
``tests/test_container.py`` checks them against the analytic first-order terms of its equations (thesis eq.
2.9) at 1e-6 of each matrix's largest entry, and for the container ship against the linear Son & Nomoto model of
MSS. ``thesis_rudder_to_roll`` returns the thesis's own design model, eq. 2.13.

Sources: the thesis [Macovez2008], the slides [DeDona2004], the container ship [SonNomoto1981], MSS [MSS2004].
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from plant.hulls.interface import check_protocol, check_speed, own_rudder

if TYPE_CHECKING:
    import control

    from plant.hulls.interface import Vessel

STATE_NAMES = ("v", "p", "r", "phi", "psi")
OUTPUT_NAMES = ("p", "r", "phi", "psi")


def lateral_model(vessel: Vessel, rudder, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time ``(A, B, E)`` over ``[v, p, r, phi, psi]`` at the trim point of ``speed`` (m/s).

    Parameters
    ----------
    vessel : Vessel
        Any hull of the ``plant.hulls.interface.Vessel`` interface.
    rudder
        Its rudder (``vessel.default_rudder()`` or a variant; None for the default).
    speed : float
        Forward speed (m/s) within ``vessel.speed_range``.

    Returns
    -------
    A : (5, 5), B : (5, 1) per rad of rudder angle, E : (5, 3) per N, N m, N m of ``[Y, K, N]``.

    Raises
    ------
    ValueError
        If ``vessel`` lacks a member of the interface, ``rudder`` is another hull's kind, ``speed`` is outside
        its range, or its right-hand side is not finite near the trim point.
    """
    check_protocol(vessel)
    speed = check_speed(vessel, speed)
    rudder = own_rudder(vessel, rudder)
    try:
        return tuple(m.copy() for m in _cached_lateral_model(vessel, rudder, speed))
    except TypeError:  # an unhashable user hull: no cache
        return _lateral_model(vessel, rudder, speed)


@lru_cache(maxsize=64)
def _cached_lateral_model(vessel, rudder, speed: float):
    return _lateral_model(vessel, rudder, speed)


def _lateral_model(vessel, rudder, speed: float):
    f = vessel.lateral_rhs(rudder, speed)
    A, BE = numerical_jacobians(lambda x, u: f(x, u[0], u[1:]), np.zeros(5), np.zeros(4))
    return A, BE[:, :1], BE[:, 1:]


def linear_matrices(vessel: Vessel, rudder, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time ``(A, B)`` of equation 2.9 of the thesis [Macovez2008] for states ``[v, p, r, phi, psi]`` at
    ``speed`` (any hull)."""
    A, B, _ = lateral_model(vessel, rudder, speed)
    return A, B


def load_matrix(vessel: Vessel, rudder=None, speed: float | None = None) -> np.ndarray:
    """Continuous-time input matrix ``E`` (5x3) of the lateral wave loads ``[Y, K, N]`` (N, N m, N m).

    The loads enter the sway, roll and yaw equations like the rudder forces, ``x' = A x + B delta + E tau_w``
    (thesis eq. 2.3, 2.9); ``rudder`` defaults to the hull's own and ``speed`` to the middle of its range.
    """
    rudder = vessel.default_rudder() if rudder is None else rudder
    speed = 0.5 * sum(vessel.speed_range) if speed is None else speed
    return lateral_model(vessel, rudder, speed)[2]


def numerical_jacobians(f, x0, u0, step: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B) = (df/dx, df/du)`` at ``(x0, u0)`` by central differences, for any hull's ``f(x, u) -> x'``.

    Each column uses the step ``step * max(1, |z_j|)``; the truncation error is ``O(step^2)`` for smooth
    terms and ``O(step)`` for the ``z |z|`` terms of manoeuvring models, whose derivative at 0 is 0.

    Raises
    ------
    ValueError
        If ``f`` returns a non-finite derivative at a perturbed point.
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    u0 = np.asarray(u0, dtype=float).ravel()

    def columns(z0, call):
        cols = []
        for j in range(z0.size):
            h = step * max(1.0, abs(z0[j]))
            e = np.zeros(z0.size)
            e[j] = h
            col = (np.asarray(call(z0 + e), dtype=float) - np.asarray(call(z0 - e), dtype=float)) / (2 * h)
            if not np.all(np.isfinite(col)):
                raise ValueError(f"numerical_jacobians: f is not finite near the point (column {j})")
            cols.append(col)
        return np.column_stack(cols)

    return columns(x0, lambda x: f(x, u0)), columns(u0, lambda u: f(x0, u))


def linearize(vessel: Vessel, rudder, speed: float) -> control.StateSpace:
    """Continuous-time linear model from rudder angle to ``y = [p, r, phi, psi]`` (equations 2.9-2.10 of the thesis).

    Parameters
    ----------
    vessel : Vessel
        Any hull of the ``plant.hulls.interface.Vessel`` interface.
    rudder
        Its rudder.
    speed : float
        Forward speed ``U`` (m/s, > 0) of the linearisation point.

    Returns
    -------
    control.StateSpace
        States ``[v, p, r, phi, psi]``, input rudder angle (rad), outputs ``[p, r, phi, psi]``.
    """
    import control  # python-control (and its matplotlib) only where a control object is asked for

    A, B = linear_matrices(vessel, rudder, speed)
    C = np.zeros((4, 5))
    C[0, 1] = C[1, 2] = C[2, 3] = C[3, 4] = 1.0
    return control.ss(A, B, C, np.zeros((4, 1)), inputs=["delta"], outputs=list(OUTPUT_NAMES),
                      states=list(STATE_NAMES))


def rudder_to_roll(vessel: Vessel, rudder, speed: float) -> control.TransferFunction:
    """Rudder-to-roll transfer function ``phi(s)/delta(s)`` of the hull, in the form of equation 2.11 of the thesis."""
    import control
    from scipy import signal

    A, B = linear_matrices(vessel, rudder, speed)
    C = np.zeros((1, 5))
    C[0, 3] = 1.0
    # psi is unobservable from phi; drop it so the TF has the thesis's fourth-order form.
    num, den = signal.ss2tf(A[:4, :4], B[:4], C[:, :4], np.zeros((1, 1)))
    num = np.trim_zeros(np.where(np.abs(num[0]) < 1e-9 * np.abs(num[0]).max(), 0.0, num[0]), "f")
    return control.tf(num, den)


def thesis_rudder_to_roll() -> control.TransferFunction:
    """The thesis design model, equation 2.13 of [Macovez2008] (8 m/s, thesis parameters).

    .. math::

        G_\\phi(s) = \\frac{-0.13291 (s + 0.3493)(s - 0.1808)}
                         {(s + 0.04306)(s + 0.4387)(s^2 + 0.1945 s + 1.074)}
    """
    import control

    num = -0.13291 * np.polymul([1.0, 0.3493], [1.0, -0.1808])
    den = np.polymul(np.polymul([1.0, 0.04306], [1.0, 0.4387]), [1.0, 0.1945, 1.074])
    return control.tf(num, den)


def roll_mode(vessel: Vessel, rudder, speed: float) -> tuple[float, float]:
    """``(omega_n, zeta)``: natural frequency (rad/s) and damping ratio of the hull's roll mode at ``speed``.

    The roll mode is the complex eigenvalue pair of ``A`` (``lateral_model``) whose eigenvector has the
    largest roll-angle share; ``omega_n = |lambda|``, ``zeta = -Re(lambda) / |lambda|``.

    Raises
    ------
    ValueError
        If the linearisation has no oscillatory mode (a hull that does not roll back).
    """
    A = lateral_model(vessel, rudder, speed)[0][:4, :4]
    lam, vec = np.linalg.eig(A)
    pairs = [k for k in range(lam.size) if lam[k].imag > 0]
    if not pairs:
        raise ValueError(f"the {vessel.name} linearisation at {speed:g} m/s has no oscillatory roll mode "
                         f"(eigenvalues {np.round(lam, 4)})")
    k = max(pairs, key=lambda j: abs(vec[3, j]) / np.linalg.norm(vec[:, j]))
    return float(abs(lam[k])), float(-lam[k].real / abs(lam[k]))


def rudder_authority(vessel: Vessel, rudder, speed: float) -> float:
    """``|phi / delta|(j omega_n)``: roll angle per rad of rudder at the roll resonance (``roll_mode``), the
    rudder's leverage on the motion it is there to reduce."""
    A, B, _ = lateral_model(vessel, rudder, speed)
    wn, _ = roll_mode(vessel, rudder, speed)
    x = np.linalg.solve(1j * wn * np.eye(4) - A[:4, :4], B[:4, 0])
    return float(abs(x[3]))
