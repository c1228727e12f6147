"""A hull from its main particulars and linear coefficients: the template for your own ship.

``LinearHull`` implements ``plant.hulls.interface.Vessel`` with a linear four-degree-of-freedom lateral model
(sway, roll, yaw and the heading) at constant forward speed ``U``, a rudder force proportional to the rudder angle, and
the long-wave roll moment of the waves. Every coefficient is a field with its unit; where the field is ``None`` the
class computes it from the main particulars by the regression or rule named beside it, so that a hull can be
sketched from ``length, beam, draught, block_coefficient, GM, KG`` and refined coefficient by coefficient as
better numbers arrive (a seakeeping code for the roll inertia and the wave loads, roll-decay model tests for
the roll damping, planar-motion model tests for the manoeuvring derivatives).

The model
---------
States ``x = [v, p, r, phi, psi]`` (sway velocity m/s, roll rate rad/s, yaw rate rad/s, roll and heading
angles rad), rudder angle ``delta`` (rad, positive to port: the rudder's force pushes the stern to starboard),
lateral loads ``tau = [Y, K, N]`` (N, N m, N m), axes x forward, y starboard, z down, origin at the centre of
gravity G ([Fossen2021] ch. 6-7):

.. math::

    (m - Y_{\\dot v}) \\dot v - Y_{\\dot r} \\dot r &= Y_v v + (Y_r - m U) r + Y_\\delta \\delta + Y \\\\
    -N_{\\dot v} \\dot v + (I_z - N_{\\dot r}) \\dot r &= N_v v + N_r r + N_\\delta \\delta + N \\\\
    (I_x + A_{44}) \\dot p &= -B_{44} p - \\rho g \\nabla GM \\, \\phi
        - z_H (Y_v v + Y_r r) - z_R Y_\\delta \\delta + K \\\\
    \\dot\\phi = p, &\\qquad \\dot\\psi = r .

- Sway and yaw: the linear manoeuvring derivatives of Clarke, Gedling & Hine (1983) [Clarke1983], as
  Fossen (2021) [Fossen2021] gives them (prime system: ``Y_v' = Y_v / (rho/2 L^2 U)``,
  ``Y_r' = Y_r / (rho/2 L^3 U)``, ``N_v' = N_v / (rho/2 L^3 U)``, ``N_r' = N_r / (rho/2 L^4 U)``, the
  added masses over ``rho/2 L^3``, ``rho/2 L^4`` and ``rho/2 L^5``). The centripetal term ``-m U r`` is the
  rigid body's, not a hydrodynamic one.
- Roll: inertia ``I_x = m k_xx^2`` plus the added inertia ``A_44`` (a fraction of ``I_x``: from a strip-theory or
  panel code, typically 10-30 %), restoring ``rho g nabla GM``, and the linear equivalent damping
  ``B_44 = 2 zeta omega_n (I_x + A_44)`` with ``zeta`` the damping ratio a roll-decay test at the speed gives.
  The hull's lateral hydrodynamic force acts ``z_H`` below G (default: half the draught above the keel), the
  rudder's force ``z_R`` below G: this is the rudder's roll moment, and the heel in a turn.
- Rudder: ``Y_delta = rho/2 (k_U U)^2 A_R C_L_delta``, with the lift slope of a low-aspect-ratio foil
  (Whicker & Fehlner 1958 [WhickerFehlner1958]): ``C_L_delta = 1.8 pi Lambda / (sqrt(Lambda^2 + 4) + 1.8)``
  for an aspect ratio ``Lambda``; ``k_U`` accounts for the propeller's slipstream (1 for a rudder outside it);
  ``N_delta = x_R Y_delta`` with ``x_R < 0`` aft of G.
- Steering machinery: magnitude and rate limits and a first-order servo time constant (``plant.rudder``).
- Waves: only the roll moment, the Froude-Krylov moment of a long wave's slope on a ship that follows it,
  ``K = r_e rho g nabla GM k zeta sin(chi) sinc(k L cos(chi) / 2)`` per wave component of amplitude ``zeta``,
  wave number ``k`` and heading ``chi`` (90 deg: beam seas), with the effective-slope coefficient ``r_e``
  of the IMO weather criterion [IMO2008] (about 0.8). It is a first model; replace ``wave_gain`` with a
  seakeeping code's force transfer functions (e.g. a panel code's RAO table) when you have them. No wave sway
  force or yaw moment is applied: in a manoeuvring model written in absolute velocities they would act
  through ``z_H``
  as a spurious roll moment.

The module needs numpy and nothing of rudder-rhc, so that a copy of it is a hull file of its own.

Sources: [Clarke1983], [Fossen2021], [WhickerFehlner1958], [IMO2008].
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields

import numpy as np

# plant.units' DEG and KNOT restated: the template imports nothing of the package, so that it can be copied alone.
_DEG = math.pi / 180.0
_KNOT = 1852.0 / 3600.0
# A Froude number U / sqrt(g L) beyond which the top of a speed range is warned of: displacement hulls sail below
# about 0.4; a range typed in knots lands around 0.5-0.6 (a 120 m hull at 20 "m/s": 0.58).
FROUDE_WARNING = 0.45


@dataclass(frozen=True)
class TemplateRudder:
    """The rudder of a ``LinearHull`` (all rudders together for a twin-rudder ship).

    Attributes
    ----------
    area : float
        Lateral area ``A_R`` (m^2).
    aspect_ratio : float
        Effective aspect ratio ``Lambda`` (span^2 / area; about twice the geometric one for a rudder under a
        hull that acts as a mirror plane).
    slipstream : float
        Flow speed at the rudder over the ship's speed, ``k_U`` (1 outside the propeller's slipstream,
        1.1-1.4 in it).
    """

    area: float = 10.0
    aspect_ratio: float = 3.0
    slipstream: float = 1.0

    @property
    def lift_slope(self) -> float:
        """``C_L_delta = 1.8 pi Lambda / (sqrt(Lambda^2 + 4) + 1.8)`` per rad (module docstring)."""
        lam = self.aspect_ratio
        return 1.8 * math.pi * lam / (math.sqrt(lam * lam + 4.0) + 1.8)


def roll_gyradius_for_period(period: float, GM: float, roll_added_inertia: float = 0.2, g: float = 9.81) -> float:
    """``k_xx`` (m) that gives the uncoupled natural roll period ``period`` (s) of ``LinearHull``'s roll.

    ``T = 2 pi sqrt((1 + a) m k_xx^2 / (m g GM))`` with ``a = A_44 / I_x``, so
    ``k_xx = T sqrt(g GM) / (2 pi sqrt(1 + a))``. The hull's roll mode at speed (``rrs vessels --check``)
    differs from it by its coupling with sway and yaw and by its damping.
    """
    for name, value in (("period", period), ("GM", GM), ("g", g)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not (math.isfinite(roll_added_inertia) and roll_added_inertia >= 0):
        raise ValueError(f"roll_added_inertia must be >= 0 (A_44 / I_x), got {roll_added_inertia!r}")
    return period * math.sqrt(g * GM) / (2 * math.pi * math.sqrt(1.0 + roll_added_inertia))


def _check_subclass(hull) -> None:
    """Refuse the two silent slips of a hull written as a subclass: values set on a class that is not itself a
    dataclass (the dataclass ``__init__`` then writes the template's defaults over them), and a subclass that
    keeps the template's name; warn of a field the template does not have (a misspelt one changes nothing)."""
    cls = type(hull)
    if cls is LinearHull:
        return
    names = {f.name for f in fields(LinearHull)}
    if "__dataclass_fields__" not in cls.__dict__:
        shadowed = sorted(names & set(cls.__dict__))
        if shadowed:
            raise ValueError(f"{cls.__name__} sets {', '.join(shadowed)} but is not a dataclass, so the template's "
                             f"values are used: decorate it with @dataclass")
    if hull.name == LinearHull.name:
        raise ValueError(f"{cls.__name__}.name is still {LinearHull.name!r}: give the hull its own name (tables, "
                         "rrs and the JSON records show it)")
    # A misspelt field ("breadth" for beam) is a new field of the subclass that nothing reads, and the template's
    # value stays in force; a field of the subclass's own (read by a method it overrides) is legitimate, so warn.
    extra = [f.name for f in fields(cls) if f.name not in names]
    if extra:
        warnings.warn(f"{cls.__name__} adds fields the template does not read: {', '.join(extra)}; unless a method "
                      f"of {cls.__name__} reads them they change nothing (a misspelt field leaves the template's "
                      f"value)", UserWarning, stacklevel=4)


@dataclass(frozen=True)
class LinearHull:
    """A ship's linear sway-roll-yaw model with rudder, servo and wave roll moment from its main particulars.

    Give the main particulars; leave a coefficient ``None`` to have it computed by the rule in its description.
    Copy the class (or subclass it, or build it with your numbers) for your own ship; ``rrs vessels --check``
    checks it.

    Attributes
    ----------
    name : str
        Short name for tables and ``rrs``.
    length, beam, draught : float
        Length between perpendiculars ``L``, beam ``B`` and draught ``T`` (m).
    block_coefficient : float
        ``C_B = nabla / (L B T)`` (-); from a booklet's displacement ``Delta`` (kg), ``Delta / (rho L B T)``.
    GM : float
        Transverse metacentric height (m), from the stability booklet for the loading condition.
    KG : float or None
        Height of G above the keel (m); None: ``KM - GM`` with ``KM`` of a wall-sided hull,
        ``T / 2 + B^2 / (12 C_B T)`` (a rough estimate: take the stability booklet's).
    speed_range : tuple of float
        Speeds (m/s) over which the coefficients hold.
    roll_gyradius : float or None
        Roll radius of gyration in air ``k_xx`` (m); None: ``0.40 B`` (0.35-0.45 B is usual). A stability
        booklet's roll period gives it: ``roll_gyradius_for_period``.
    roll_added_inertia : float
        ``A_44 / I_x`` (-), from a seakeeping code (typically 0.1-0.3).
    roll_damping : float
        Linear equivalent roll damping ratio ``zeta`` at speed (-), from roll-decay tests (0.05-0.15).
    yaw_gyradius : float or None
        Yaw radius of gyration ``k_zz`` (m); None: ``0.25 L``.
    derivatives : dict or None
        Nondimensional manoeuvring derivatives ``Yv, Yr, Nv, Nr, Yvdot, Yrdot, Nvdot, Nrdot`` in the prime
        system of the module docstring (from model tests); a key left out is Clarke et al. (1983)'s regression.
    lateral_lever : float or None
        ``z_H``: depth of the hull's lateral hydrodynamic force below G (m); None: ``KG - T / 2``.
    rudder_x, rudder_z : float or None
        Rudder force position (m): ``x_R`` (negative aft of G; None: ``-L / 2``) and depth below G ``z_R``
        (None: ``KG - T / 2``).
    max_angle, max_rate, servo_time_constant : float
        Steering machinery: rudder angle limit (rad), rate limit (rad/s), servo time constant (s); default 30 deg,
        10 deg/s and 0.4 s.
    effective_slope : float
        ``r_e`` of the wave roll moment (-).
    rudder : TemplateRudder
        The rudder (area, aspect ratio, slipstream factor).
    deck_point : tuple of float
        ``(x, z)`` (m, from G, z down) where the motion induced interruptions and the lateral force are measured:
        where the crew works (a bridge wing, a flight deck); default on the centreline 5 m above G.
    rho, g : float
        Water density (kg/m^3, default 1025: sea water) and gravity (m/s^2, default 9.81).
    source : str
        Where the numbers come from.
    """

    name: str = "template"
    length: float = 90.0
    beam: float = 13.0
    draught: float = 4.2
    block_coefficient: float = 0.50
    GM: float = 1.1
    KG: float | None = 6.0
    speed_range: tuple[float, float] = (3.0, 11.0)
    roll_gyradius: float | None = None
    roll_added_inertia: float = 0.2
    roll_damping: float = 0.08
    yaw_gyradius: float | None = None
    derivatives: dict | None = None
    lateral_lever: float | None = None
    rudder_x: float | None = None
    rudder_z: float | None = None
    max_angle: float = 30 * _DEG
    max_rate: float = 10 * _DEG
    servo_time_constant: float = 0.4
    effective_slope: float = 0.8
    rudder: TemplateRudder = field(default_factory=TemplateRudder)
    deck_point: tuple[float, float] = (0.0, -5.0)
    rho: float = 1025.0
    g: float = 9.81
    source: str = "plant.hulls.template: a 90 m corvette-like hull from regression formulas, no published model"

    def __post_init__(self) -> None:
        _check_subclass(self)
        for name in ("length", "beam", "draught", "block_coefficient", "rho", "g", "roll_damping",
                     "max_angle", "max_rate", "effective_slope"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{type(self).__name__}.{name} must be a positive finite number, got {value!r}")
        cls = type(self).__name__
        # Ranges that catch a value in the wrong unit (degrees, percent, milliseconds) where the member is named.
        for name, high, why in (("roll_damping", 1.0, "a ratio, not a percentage"),
                                ("max_angle", math.pi / 2, "rad, not deg"), ("max_rate", 1.0, "rad/s, not deg/s"),
                                ("servo_time_constant", 10.0, "s; a steering gear answers within seconds")):
            if not getattr(self, name) <= high:
                raise ValueError(f"{cls}.{name} = {getattr(self, name)!r} is beyond {high:.4g} ({why})")
        if not self.servo_time_constant >= 0:
            raise ValueError(f"{cls}.servo_time_constant must be >= 0 s, got {self.servo_time_constant!r}")
        lo, hi = self.speed_range
        if not (0 < lo < hi):
            raise ValueError(f"{cls}.speed_range must be (lowest, highest) in m/s with 0 < lowest < highest, got "
                             f"{self.speed_range!r}")
        froude = hi / math.sqrt(self.g * self.length)
        if froude > FROUDE_WARNING:
            warnings.warn(f"{cls}.speed_range tops out at {hi:g} m/s ({hi / _KNOT:.3g} kn), Froude number {froude:.3g} "
                          f"on {self.length:g} m: beyond {FROUDE_WARNING:g} a displacement hull's regressions (Clarke "
                          f"et al. 1983) are stretched; if {hi:g} is the top speed in kn, give {hi * _KNOT:.4g} m/s",
                          UserWarning, stacklevel=3)
        if not self.block_coefficient <= 1.0:
            raise ValueError(f"{type(self).__name__}.block_coefficient must be in (0, 1], got "
                             f"{self.block_coefficient}")
        unknown = set(self.derivatives or {}) - set(CLARKE_DERIVATIVES)
        if unknown:
            raise ValueError(f"{type(self).__name__}.derivatives: unknown keys {sorted(unknown)}; the keys are "
                             f"{list(CLARKE_DERIVATIVES)}")

    # --- hydrostatics and inertia -----------------------------------------------------------------------------
    @property
    def displacement(self) -> float:
        """Displaced volume ``nabla = C_B L B T`` (m^3)."""
        return self.block_coefficient * self.length * self.beam * self.draught

    @property
    def mass(self) -> float:
        """``m = rho nabla`` (kg)."""
        return self.rho * self.displacement

    @property
    def restoring(self) -> float:
        """Linear roll restoring coefficient ``rho g nabla GM`` (N m/rad)."""
        return self.rho * self.g * self.displacement * self.GM

    @property
    def kg(self) -> float:
        """Height of G above the keel in force (m): ``KG`` or the wall-sided estimate (``KG`` field)."""
        if self.KG is not None:
            return float(self.KG)
        km = 0.5 * self.draught + self.beam**2 / (12.0 * self.block_coefficient * self.draught)
        return km - self.GM

    @property
    def roll_inertia(self) -> float:
        """``I_x + A_44 = (1 + A_44 / I_x) m k_xx^2`` (kg m^2)."""
        k = 0.40 * self.beam if self.roll_gyradius is None else self.roll_gyradius
        return (1.0 + self.roll_added_inertia) * self.mass * k * k

    @property
    def yaw_inertia(self) -> float:
        """``I_z = m k_zz^2`` (kg m^2), without the added inertia (that is ``N_rdot``)."""
        k = 0.25 * self.length if self.yaw_gyradius is None else self.yaw_gyradius
        return self.mass * k * k

    def coefficients(self) -> dict:
        """The nondimensional manoeuvring derivatives in force (``derivatives`` over Clarke et al. 1983)."""
        out = clarke_derivatives(self.length, self.beam, self.draught, self.block_coefficient)
        out.update(self.derivatives or {})
        return out

    # --- plant.hulls.interface.Vessel ---------------------------------------------------------------------------
    def default_rudder(self) -> TemplateRudder:
        """The hull's rudder (``rudder``)."""
        return self.rudder

    def machinery(self) -> dict:
        """The steering machinery's limits (rad, rad/s) and servo time constant (s)."""
        return {"max_angle": self.max_angle, "max_rate": self.max_rate, "time_constant": self.servo_time_constant}

    def matrices(self, rudder: TemplateRudder, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, E)`` of ``x' = A x + B delta + E tau`` over ``[v, p, r, phi, psi]`` at ``speed`` (m/s)."""
        U, L, rho = float(speed), self.length, self.rho
        c, m = self.coefficients(), self.mass
        half = 0.5 * rho
        Yv, Yr = half * L**2 * U * c["Yv"], half * L**3 * U * c["Yr"]
        Nv, Nr = half * L**3 * U * c["Nv"], half * L**4 * U * c["Nr"]
        Yvd, Yrd = half * L**3 * c["Yvdot"], half * L**4 * c["Yrdot"]
        Nvd, Nrd = half * L**4 * c["Nvdot"], half * L**5 * c["Nrdot"]
        lever = self.kg - 0.5 * self.draught
        zH = lever if self.lateral_lever is None else self.lateral_lever
        zR = lever if self.rudder_z is None else self.rudder_z
        xR = -0.5 * L if self.rudder_x is None else self.rudder_x
        Yd = half * (rudder.slipstream * U) ** 2 * rudder.area * rudder.lift_slope
        Ix = self.roll_inertia
        wn = math.sqrt(self.restoring / Ix)
        # Sway and yaw share their accelerations through the added masses: solve M [v', r']' = rhs.
        M = np.array([[m - Yvd, -Yrd], [-Nvd, self.yaw_inertia - Nrd]])
        Minv = np.linalg.inv(M)
        F = np.array([[Yv, Yr - m * U], [Nv, Nr]])        # on [v, r]
        G = np.array([Yd, xR * Yd])                         # on delta
        vr, vr_d = Minv @ F, Minv @ G
        A = np.zeros((5, 5))
        A[0, 0], A[0, 2] = vr[0]
        A[2, 0], A[2, 2] = vr[1]
        A[1, 0], A[1, 2] = -zH * Yv / Ix, -zH * Yr / Ix
        A[1, 1], A[1, 3] = -2.0 * self.roll_damping * wn, -wn * wn
        A[3, 1] = A[4, 2] = 1.0
        B = np.array([[vr_d[0]], [-zR * Yd / Ix], [vr_d[1]], [0.0], [0.0]])
        E = np.zeros((5, 3))
        E[[0, 2], 0], E[[0, 2], 2] = Minv[:, 0], Minv[:, 1]
        E[1, 1] = 1.0 / Ix
        return A, B, E

    def lateral_rhs(self, rudder: TemplateRudder, speed: float):
        """``f(x, delta, tau) = A x + B delta + E tau`` at ``speed`` (``plant.hulls.interface.Vessel``)."""
        A, B, E = self.matrices(rudder, speed)
        return lambda x, delta, tau: A @ np.asarray(x, float) + B[:, 0] * delta + E @ np.asarray(tau, float)

    def simulation_rhs(self, rudder: TemplateRudder, speed: float):
        """``(x0, f)`` over ``[u, v, p, r, phi, psi]``: the linear model at constant surge speed ``speed``."""
        A, B, E = self.matrices(rudder, speed)

        def f(state, delta, Y, K, N):
            d = A @ np.asarray(state[1:6], dtype=float) + B[:, 0] * delta + E @ np.array([Y, K, N])
            return (0.0, d[0], d[1], d[2], d[3], d[4])

        return np.array([float(speed), 0.0, 0.0, 0.0, 0.0, 0.0]), f

    def wave_gain(self, rudder: TemplateRudder, speed: float, heading: float, omega) -> np.ndarray:
        """Complex ``[Y, K, N]`` per metre of wave amplitude at wave frequencies ``omega`` (rad/s), shape
        ``(3, n)``: the long-wave roll moment of the module docstring (deep water, ``k = omega^2 / g``)."""
        w = np.asarray(omega, dtype=float)
        k = w * w / self.g
        sinc = np.sinc(0.5 * k * self.length * math.cos(heading) / math.pi)  # numpy's sinc is sin(pi x)/(pi x)
        out = np.zeros((3,) + w.shape, dtype=complex)
        out[1] = 1j * self.effective_slope * self.restoring * k * math.sin(heading) * sinc
        return out


CLARKE_DERIVATIVES = ("Yv", "Yr", "Nv", "Nr", "Yvdot", "Yrdot", "Nvdot", "Nrdot")


def clarke_derivatives(length: float, beam: float, draught: float, block_coefficient: float) -> dict:
    """Nondimensional linear manoeuvring derivatives (prime system) by Clarke, Gedling and Hine [Clarke1983].

    With ``S = pi (T / L)^2``:
    ``Yv = -S (1 + 0.40 C_B B / T)``, ``Yr = -S (-1/2 + 2.2 B / L - 0.080 B / T)``,
    ``Nv = -S (1/2 + 2.4 T / L)``, ``Nr = -S (1/4 + 0.039 B / T - 0.56 B / L)``,
    ``Yvdot = -S (1 + 0.16 C_B B / T - 5.1 (B / L)^2)``, ``Yrdot = -S (0.67 B / L - 0.0033 (B / T)^2)``,
    ``Nvdot = -S (1.1 B / L - 0.041 B / T)``, ``Nrdot = -S (1/12 + 0.017 C_B B / T - 0.33 B / L)``.
    """
    L, B, T, cb = float(length), float(beam), float(draught), float(block_coefficient)
    S = math.pi * (T / L) ** 2
    return {
        "Yv": -S * (1.0 + 0.40 * cb * B / T),
        "Yr": -S * (-0.5 + 2.2 * B / L - 0.080 * B / T),
        "Nv": -S * (0.5 + 2.4 * T / L),
        "Nr": -S * (0.25 + 0.039 * B / T - 0.56 * B / L),
        "Yvdot": -S * (1.0 + 0.16 * cb * B / T - 5.1 * (B / L) ** 2),
        "Yrdot": -S * (0.67 * B / L - 0.0033 * (B / T) ** 2),
        "Nvdot": -S * (1.1 * B / L - 0.041 * B / T),
        "Nrdot": -S * (1.0 / 12.0 + 0.017 * cb * B / T - 0.33 * B / L),
    }
