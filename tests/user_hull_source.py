"""The source of a user's hull file, as a naval architect writes one against ``plant.hulls.interface.Vessel`` (it
needs nothing of the package), for the tests that load it by its path or from the current folder.

Its limits differ from every built-in hull's and from the controller's defaults: rudder 33 deg, 7 deg/s, servo
0.4 s, speeds 2-10 m/s (3.9-19.4 kn). ``variant`` replaces one line of it to make the mistakes a user makes.
"""

HULL = '''\
import math
from dataclasses import dataclass

import numpy as np

DEG = math.pi / 180


@dataclass(frozen=True)
class TwinRudder:
    area: float = 5.0        # m^2, both rudders
    lift_slope: float = 3.0  # C_L per rad
    z_arm: float = 2.5       # m, centre of effort below G
    x_arm: float = -30.0     # m, aft of G


@dataclass(frozen=True)
class Patrol:
    name: str = "patrol"
    length: float = 65.0
    beam: float = 10.5
    draught: float = 3.2
    displacement: float = 1200.0
    GM: float = 1.1
    rho: float = 1025.0
    g: float = 9.81
    speed_range: tuple = (2.0, 10.0)
    source: str = "a test of rudder-rhc"
    roll_damping: float = 0.07

    @property
    def restoring(self) -> float:
        return self.rho * self.g * self.displacement * self.GM

    def default_rudder(self):
        return TwinRudder()

    def machinery(self) -> dict:
        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}

    def matrices(self, rudder, speed):
        mass = self.rho * self.displacement
        Ix = 1.2 * mass * (0.4 * self.beam) ** 2
        Iz = 1.5 * mass * (0.25 * self.length) ** 2
        s = speed / 8.0
        wn = math.sqrt(self.restoring / Ix)
        Yd = 0.5 * self.rho * speed * speed * rudder.area * rudder.lift_slope
        A = np.array([[-0.3 * s, 0.0, -1.0 * s, 0.0, 0.0],
                      [0.0, -2 * self.roll_damping * wn, -0.8 * s, -wn * wn, 0.0],
                      [-0.02 * s, 0.0, -0.5 * s, 0.0, 0.0],
                      [0.0, 1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 1.0, 0.0, 0.0]])
        B = np.array([[Yd / (2 * mass)], [-rudder.z_arm * Yd / Ix], [rudder.x_arm * Yd / Iz], [0.0], [0.0]])
        E = np.zeros((5, 3))
        E[0, 0], E[1, 1], E[2, 2] = 1 / (2 * mass), 1 / Ix, 1 / Iz
        return A, B, E

    def lateral_rhs(self, rudder, speed: float):
        A, B, E = self.matrices(rudder, speed)
        return lambda x, delta, tau: A @ np.asarray(x, float) + B[:, 0] * delta + E @ np.asarray(tau, float)

    def simulation_rhs(self, rudder, speed: float):
        A, B, E = self.matrices(rudder, speed)

        def f(state, delta, Y, K, N):
            d = A @ np.array(state[1:6]) + B[:, 0] * delta + E @ np.array([Y, K, N])
            return (0.0, d[0], d[1], d[2], d[3], d[4])

        return np.array([speed, 0.0, 0.0, 0.0, 0.0, 0.0]), f

    def wave_gain(self, rudder, speed: float, heading: float, omega) -> np.ndarray:
        w = np.asarray(omega, dtype=float)
        k = w * w / self.g
        x = 0.5 * k * self.length * math.cos(heading)
        out = np.zeros((3,) + w.shape, dtype=complex)
        out[1] = 1j * self.restoring * k * math.sin(heading) * np.sinc(x / math.pi)
        return out
'''

# The mistakes: (line of HULL, what replaces it).
VARIANTS = {
    "negative GM": ("    GM: float = 1.1", "    GM: float = -0.2"),
    "degrees": ('        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}',
                '        return {"max_angle": 33, "max_rate": 7 * DEG, "time_constant": 0.4}'),
    "degrees per second": ('        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}',
                           '        return {"max_angle": 33 * DEG, "max_rate": 7, "time_constant": 0.4}'),
    "zero rudder": ('        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}',
                    '        return {"max_angle": 0.0, "max_rate": 7 * DEG, "time_constant": 0.4}'),
    "fast steering gear": ('        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}',
                           '        return {"max_angle": 33 * DEG, "max_rate": 1.2, "time_constant": 0.4}'),
    "servo in milliseconds": ('        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 0.4}',
                              '        return {"max_angle": 33 * DEG, "max_rate": 7 * DEG, "time_constant": 400}'),
    "speed range in knots": ("    speed_range: tuple = (2.0, 10.0)", "    speed_range: tuple = (4.0, 30.0)"),
    "wave gain shape": ("        return out", "        return out[1]"),
    "math domain": ("        wn = math.sqrt(self.restoring / Ix)", "        wn = math.sqrt(-self.restoring / Ix)"),
    "constructor arguments": ("    @property",
                              '    def __init__(self, GM):\n        object.__setattr__(self, "GM", GM)\n\n'
                              "    @property"),
    "own exception": ("        return TwinRudder()", '        raise RuntimeError("rudder data not yet entered")'),
}


def variant(name: str | None = None) -> str:
    """``HULL``, or ``HULL`` with the mistake ``name`` of ``VARIANTS``."""
    if name is None:
        return HULL
    old, new = VARIANTS[name]
    assert HULL.count(old) == 1, old
    return HULL.replace(old, new)


def line_of(text: str, source: str) -> int:
    """The 1-based line number of ``text`` in ``source``."""
    return source.splitlines().index(text) + 1
