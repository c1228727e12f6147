"""PD course autopilot: it keeps the heading while the stabiliser is off, and beside the comparators.

While the stabiliser is off (identification phase, open-loop reference runs) a PD autopilot keeps the
heading, and it is added to the comparators' roll command, as in fielded rudder-roll systems. It is designed
on the first-order Nomoto approximation ``r/delta = K / (T s + 1)`` of the linearised hull (``K`` the yaw-rate
DC gain, ``T`` the time constant of the slow hull pole): with ``delta = kp (psi - psi_ref) + kd r`` the
heading loop ``T psi'' + psi' = K delta`` has the characteristic polynomial
``T s^2 + (1 - K kd) s - K kp``, so ``kp = -wn^2 T / K`` and ``kd = -(2 zeta wn T - 1) / K`` place it at
natural frequency ``wn`` and damping ``zeta``, for a directionally unstable hull (``T < 0``) too.
``K < 0`` for this hull (positive rudder turns to port),
so both gains are positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.hulls.linearize import linear_matrices
from rhc.interface import Telemetry


@dataclass
class CourseAutopilot:
    """``delta = kp (psi - psi_ref) + kd r`` (rad), the heading-keeping rudder command.

    Parameters
    ----------
    kp : float
        Heading gain (rad rudder per rad heading error).
    kd : float
        Yaw-rate gain (rad rudder per rad/s).
    psi_ref : float
        Reference heading (rad).
    """

    kp: float
    kd: float
    psi_ref: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "psi_ref"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"CourseAutopilot.{name} must be finite")

    @classmethod
    def design(cls, vessel, rudder, speed: float, bandwidth: float = 0.05,
               damping: float = 0.8) -> CourseAutopilot:
        """Pole placement on the Nomoto model of the hull at ``speed`` (see the module docstring)."""
        if not (math.isfinite(bandwidth) and bandwidth > 0 and math.isfinite(damping) and damping > 0):
            raise ValueError("bandwidth and damping must be positive")
        A, B = linear_matrices(vessel, rudder, speed)
        # Yaw-rate DC gain of the 4-state (v, p, r, phi) subsystem.
        K = float(-(np.linalg.solve(A[:4, :4], B[:4]))[2, 0])
        ev = np.linalg.eigvals(A[:4, :4])
        slow = ev[np.abs(ev.imag) < 1e-9].real
        # T from the slowest real pole with its sign: T < 0 for a directionally unstable hull (pole > 0), which
        # the same placement stabilises; for a stable one this is 1 / |pole|.
        T = -1.0 / float(slow[np.argmin(np.abs(slow))])
        return cls(kp=-bandwidth**2 * T / K, kd=-(2 * damping * bandwidth * T - 1.0) / K)

    def command(self, y) -> float:
        """Rudder command (rad) for a measurement ``y = [p, r, phi, psi]``: ``kp (psi - psi_ref) + kd r``.

        A NaN yaw rate counts as zero, a NaN heading as no heading error (a lost compass does not steer the ship
        towards heading 0).
        """
        r, psi = float(y[1]), float(y[3])
        r = r if math.isfinite(r) else 0.0
        e = psi - self.psi_ref if math.isfinite(psi) else 0.0
        return self.kp * e + self.kd * r

    @property
    def telemetry(self) -> Telemetry:
        return Telemetry()

    def step(self, y, u_prev: float | None = None) -> float:
        """Same as ``command`` (``rhc.interface.Controller``; ``u_prev`` is not used)."""
        return self.command(y)

    def reset(self, x0=None) -> None:
        """The autopilot is static; nothing to reset."""
