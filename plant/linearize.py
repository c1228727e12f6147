"""Linear rudder-to-motion model of the hull at a service speed (thesis sec. 2.3, eq. 2.5-2.13).

Around straight-ahead motion ``u = U``, ``v = p = r = phi = 0`` the surge equation decouples and the
remaining states ``x = [v, p, r, phi, psi]`` obey ``x' = A x + B delta`` with (thesis eq. 2.6-2.9)

.. math::

    A = \\begin{bmatrix} M^{-1} F_{3\\times4} & 0 \\\\ [0\\;1\\;0\\;0] & 0\\\\ [0\\;0\\;1\\;0] & 0\\end{bmatrix},
    \\qquad B = \\begin{bmatrix} M^{-1} G \\\\ 0 \\\\ 0 \\end{bmatrix},

where ``F`` holds the first-order terms of ``F_2, F_4, F_6`` (DESIGN.md section 1) and
``G = dL/d delta [1, -z_r, -x_r]`` the rudder lift gradient. The outputs are ``y = [p, r, phi, psi]``
(slides eq. (9)). ``thesis_rudder_to_roll`` returns the thesis's own design model, eq. 2.13.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from plant.rudder import Rudder
from plant.vessel import NavalVessel

if TYPE_CHECKING:
    import control

STATE_NAMES = ("v", "p", "r", "phi", "psi")
OUTPUT_NAMES = ("p", "r", "phi", "psi")


def linear_matrices(vessel: NavalVessel, rudder: Rudder, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time ``(A, B)`` of thesis eq. 2.9 for states ``[v, p, r, phi, psi]`` at ``speed``."""
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a positive finite number in m/s, got {speed}")
    U, a, m = speed, abs(speed), vessel.m
    F = np.array(
        [
            [vessel.Yuv * a, 0.0, vessel.Yur * U - m * U, vessel.Yphiuu * U * U],
            [vessel.Kuv * a, vessel.Kup * a + vessel.Kp, vessel.Kur * U + m * vessel.zG * U,
             vessel.Kphiuu * U * U - vessel.restoring],
            [vessel.Nuv * a, 0.0, vessel.Nur * a - m * vessel.xG * U, vessel.Nphiuu * U * a],
        ]
    )
    Minv = vessel.mass_matrix_inverse
    G = rudder.lift_gradient(U) * np.array([1.0, -rudder.roll_arm, -rudder.yaw_arm])
    A = np.zeros((5, 5))
    A[:3, :4] = Minv @ F
    A[3, 1] = 1.0
    A[4, 2] = 1.0
    B = np.zeros((5, 1))
    B[:3, 0] = Minv @ G
    return A, B


def load_matrix(vessel: NavalVessel) -> np.ndarray:
    """Continuous-time input matrix ``E`` (5x3) of the lateral wave loads ``[Y, K, N]`` (N, N m, N m).

    The loads enter the sway, roll and yaw equations like the rudder forces, ``x' = A x + B delta + E tau_w``
    with ``E = [M^{-1}; 0; 0]`` over ``x = [v, p, r, phi, psi]`` (thesis eq. 2.3, 2.9).
    """
    E = np.zeros((5, 3))
    E[:3] = vessel.mass_matrix_inverse
    return E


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


def linearize(vessel: NavalVessel, rudder: Rudder, speed: float) -> control.StateSpace:
    """Continuous-time linear model from rudder angle to ``y = [p, r, phi, psi]`` (thesis eq. 2.9-2.10).

    Parameters
    ----------
    vessel : NavalVessel
    rudder : Rudder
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


def rudder_to_roll(vessel: NavalVessel, rudder: Rudder, speed: float) -> control.TransferFunction:
    """Rudder-to-roll transfer function ``phi(s)/delta(s)`` of our hull (thesis eq. 2.11 form)."""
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
    """The thesis design model, eq. 2.13 (8 m/s, thesis parameters).

    .. math::

        G_\\phi(s) = \\frac{-0.13291 (s + 0.3493)(s - 0.1808)}
                         {(s + 0.04306)(s + 0.4387)(s^2 + 0.1945 s + 1.074)}
    """
    import control

    num = -0.13291 * np.polymul([1.0, 0.3493], [1.0, -0.1808])
    den = np.polymul(np.polymul([1.0, 0.04306], [1.0, 0.4387]), [1.0, 0.1945, 1.074])
    return control.tf(num, den)
