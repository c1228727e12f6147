"""Discrete-time models for control: the ship part (slides eq. (1)-(2)) and the augmented model (15).

The rudder-to-motion model of the hull (``plant.linearize``) is discretised with a zero-order hold at
the control period ``Ts`` (0.25 s on the slides), giving ``x^c_{k+1} = A_c x^c_k + B_c u_k`` with
``x^c = [v, p, r, phi, psi]`` (slides eq. (1)-(2)). The wave-induced roll is the shaping filter
``x^w_{k+1} = A_w x^w_k + w_k`` over ``x^w = [phi_w, p_w]`` (slides eq. (3), (5)). Stacking both gives the
augmented model of slides eq. (15) and (9):

.. math::

    x_{k+1} = \\begin{bmatrix}A_c & 0\\\\ 0 & A_w\\end{bmatrix} x_k
            + \\begin{bmatrix}B_c\\\\ 0\\end{bmatrix} u_k + w_k, \\qquad
    y_k = [p^c + p^w,\\; r,\\; \\phi^c + \\phi^w,\\; \\psi] + n_k,

with ``x = [v, p_c, r, phi_c, psi, phi_w, p_w]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from plant.linearize import linear_matrices
from plant.rudder import Rudder
from plant.vessel import NavalVessel

AUGMENTED_STATES = ("v", "p_c", "r", "phi_c", "psi", "phi_w", "p_w")
MEASUREMENTS = ("p", "r", "phi", "psi")


def discretize(A: np.ndarray, B: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation ``(A_d, B_d)`` of ``x' = A x + B u`` with period ``Ts`` (s, > 0)."""
    if not (np.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts must be positive, got {Ts}")
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    sysd = control.c2d(control.ss(A, B, np.eye(A.shape[0]), 0.0), Ts, method="zoh")
    return np.asarray(sysd.A), np.asarray(sysd.B)


def ship_model(vessel: NavalVessel, rudder: Rudder, speed: float, Ts: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """``(A_c, B_c)`` of slides eq. (1): the ZOH-discretised linearised hull at ``speed``."""
    return discretize(*linear_matrices(vessel, rudder, speed), Ts)


@dataclass(frozen=True)
class AugmentedModel:
    """The augmented model of slides eq. (15) and (9).

    Attributes
    ----------
    A : ndarray (7, 7)
    B : ndarray (7, 1)
    C : ndarray (4, 7)
        Maps ``x`` to ``y = [p, r, phi, psi]``.
    Ts : float
        Sampling period (s).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Ts: float

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @classmethod
    def build(cls, Ac: np.ndarray, Bc: np.ndarray, Aw: np.ndarray, Ts: float = 0.25) -> AugmentedModel:
        """Stack the ship model ``(Ac, Bc)`` (5 states) and the shaping filter ``Aw`` (2x2, [phi_w, p_w])."""
        Ac, Bc, Aw = np.asarray(Ac, float), np.asarray(Bc, float).reshape(-1, 1), np.asarray(Aw, float)
        if Ac.shape != (5, 5) or Bc.shape != (5, 1):
            raise ValueError(f"Ac must be 5x5 and Bc 5x1, got {Ac.shape} and {Bc.shape}")
        if Aw.shape != (2, 2):
            raise ValueError(f"Aw must be 2x2, got {Aw.shape}")
        if not (np.all(np.isfinite(Ac)) and np.all(np.isfinite(Bc)) and np.all(np.isfinite(Aw))):
            raise ValueError("Ac, Bc and Aw must be finite")
        A = np.zeros((7, 7))
        A[:5, :5] = Ac
        A[5:, 5:] = Aw
        B = np.zeros((7, 1))
        B[:5] = Bc
        C = np.zeros((4, 7))
        C[0, 1] = C[0, 6] = 1.0  # p = p_c + p_w
        C[1, 2] = 1.0  # r
        C[2, 3] = C[2, 5] = 1.0  # phi = phi_c + phi_w
        C[3, 4] = 1.0  # psi
        return cls(A, B, C, float(Ts))

    @classmethod
    def for_ship(cls, vessel: NavalVessel, rudder: Rudder, speed: float, Aw: np.ndarray,
                 Ts: float = 0.25) -> AugmentedModel:
        """The augmented model for our hull at ``speed`` with the identified shaping filter ``Aw``."""
        Ac, Bc = ship_model(vessel, rudder, speed, Ts)
        return cls.build(Ac, Bc, Aw, Ts)
