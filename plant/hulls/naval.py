"""Four-degree-of-freedom manoeuvring model of the 51.5 m multipurpose naval vessel.

The model is the one of Blanke & Christensen (1993) as published in the MSS toolbox (``navalvessel.m``),
which the thesis [Macovez2008] (ch. 1-2, eq. 2.1-2.4 and appendix A) also uses. The parameter set and force
expressions follow MSS ``navalvessel.m`` [MSS2004]; the thesis appendix A differs in places and carries an Ixx
typo (23.763e6 instead of 2.3763e6), which is why the MSS set is the default.

State ``x = [u, v, p, r, phi, psi]`` (surge and sway speed, roll and yaw rate, roll and yaw angle) and
external forces ``tau = [X, Y, K, N]`` in body axes (x forward, y starboard, z down, origin on the
waterline 3.38 m forward of the centre of gravity). The equations are (thesis eq. 2.2)

.. math::

    (m - X_{\\dot u})\\,\\dot u = F_1, \\qquad
    M \\begin{bmatrix}\\dot v\\\\ \\dot p\\\\ \\dot r\\end{bmatrix} =
    \\begin{bmatrix}F_2\\\\ F_4\\\\ F_6\\end{bmatrix}, \\qquad \\dot\\phi = p, \\quad \\dot\\psi = r,

with the (non-symmetric) mass matrix ``M`` of thesis eq. 2.3 and the nonlinear hydrodynamic, restoring
and Coriolis terms ``F_i`` of ``NavalVessel.forces``, each including the matching component of ``tau``.
This is the bare hull: propeller thrust, rudder and wave forces all come in through ``tau``.

Its wave loads (``NavalVessel.wave_gain``) come from its first-order force RAO table ([PerezFossen2011] sec.
32.4; ``plant/hulls/data/navalvessel_force_rao.csv``, MSS, MIT licence; see ``plant/hulls/data/README.md``),
which gives, for 5 speeds x 12 headings x 40 wave frequencies, the complex force per metre of wave amplitude
``F_d(U, chi, w) = amp exp(j phase)`` for the six degrees of freedom, so that a wave component
``zeta_a cos(we t + eps)`` at the reference point produces ``amp zeta_a cos(we t + phase + eps)``.

``ForceRAO.gain`` interpolates the *real and imaginary parts* (never the wrapped phases) linearly in
speed, heading and frequency. Headings in (180, 360) deg use port/starboard symmetry: the sea from
starboard at ``chi`` is the mirror of the sea from port at ``360 - chi``, which flips the sign of sway,
roll and yaw. Outside the tabulated frequencies (0.25-2.618 rad/s) the loads are extrapolated as a
linear ramp to zero at ``w = 0`` and a ``(w_max / w)^2`` decay above ``w_max``, with the phase held;
both tails carry a negligible share of the roll excitation for the sea states of this package.

Sources: MSS [MSS2004].
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, fields
from functools import lru_cache
from importlib import resources

import numpy as np

from plant.rudder import OSWALD, STALL_DROP_ANGLE, Rudder
from plant.sea.seaway import check_heading
from plant.units import DEG, KNOT, G

# The force RAO table's speeds (0-17 kn); below 1.5 m/s the rudder hardly steers (at 1 m/s its first heel and
# the heel of the turn are both below 0.01 deg per deg and no longer of opposite sign: check_vessel's check 3).
SPEED_RANGE = (1.5, 17 * KNOT)
SOURCE = ("Blanke & Christensen (1993) 4-DOF model of the 51.5 m naval vessel as in MSS navalvessel.m "
          "(MIT licence, Copyright (c) 2004 Thor I. Fossen); force RAO table from MSS")


def _check_vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr}")
    return arr


@dataclass(frozen=True)
class NavalVessel:
    """Parameters and equations of motion of the multipurpose naval vessel [BlankeChristensen1993].

    A frozen dataclass: build variants with ``dataclasses.replace(NavalVessel(), Kp=-6e5)``. All
    coefficients are dimensional (SI); the names follow the thesis appendix A and MSS ``navalvessel.m``.

    Raises
    ------
    ValueError
        If the mass, inertias, displacement, metacentric height or density are not positive and finite,
        or if any coefficient is not finite.
    """

    rho: float = 1014.0
    g: float = G
    disp: float = 357.0
    Ixx: float = 2.3763e6
    Izz: float = 47.934e6
    GM: float = 1.1
    xG: float = -3.38
    zG: float = -1.06
    Lpp: float = 51.5
    beam: float = 8.6
    draught: float = 2.3
    U_nominal: float = 8.0
    Xud: float = -17400.0
    Xuu: float = -1960.0
    Xvr_factor: float = 0.33  # Xvr = Xvr_factor * m
    Yvd: float = -393000.0
    Ypd: float = -296000.0
    Yrd: float = -1.4e6
    Yuv: float = -11800.0
    Yur: float = 131000.0
    Yvv: float = -3700.0
    Yvr: float = -794000.0
    Yrv: float = -182000.0
    Yphiuv: float = 10800.0
    Yphiur: float = 251000.0
    Yphiuu: float = -74.0
    Kvd: float = 296000.0
    Kpd: float = -774000.0
    Krd: float = 0.0
    Kuv: float = 9260.0
    Kur: float = -102000.0
    Kvv: float = 29300.0
    Kvr: float = 621000.0
    Krv: float = 142000.0
    Kphiuv: float = -8400.0
    Kphiur: float = -196000.0
    Kphiuu: float = -1180.0
    Kup: float = -15500.0
    Kpp: float = -416000.0
    Kp: float = -500000.0
    Kphiphiphi_factor: float = -0.325  # Kphiphiphi = factor * m * g
    Nvd: float = 538000.0
    Npd: float = 0.0
    Nrd: float = -38.7e6
    Nuv: float = -92000.0
    Nur: float = -4.71e6
    Nrr: float = -202e6
    Nrv: float = -15.6e6
    Nphiuv: float = -214000.0
    Nphiur: float = -4.98e6
    Nphiuu: float = -8000.0
    _Minv: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name.startswith("_"):
                continue
            value = getattr(self, f.name)
            if not math.isfinite(value):
                raise ValueError(f"NavalVessel.{f.name} must be finite, got {value}")
        for name in ("rho", "g", "disp", "Ixx", "Izz", "GM", "Lpp", "beam", "draught", "U_nominal"):
            if getattr(self, name) <= 0:
                raise ValueError(f"NavalVessel.{name} must be positive, got {getattr(self, name)}")
        # Damping derivatives must dissipate: a positive one gives a hull that rolls or yaws itself up.
        for name in ("Kp", "Kpp", "Kup", "Nrr", "Xuu"):
            if getattr(self, name) > 0:
                raise ValueError(f"NavalVessel.{name} must be <= 0 (a damping derivative), got {getattr(self, name)}")
        if self.m - self.Xud <= 0:
            raise ValueError("NavalVessel: surge mass m - Xud must be positive")
        M = self.mass_matrix
        if abs(np.linalg.det(M)) < 1e-12 * abs(np.prod(np.diag(M))):
            raise ValueError("NavalVessel: the sway/roll/yaw mass matrix is singular")
        object.__setattr__(self, "_Minv", np.linalg.inv(M))

    # The plant.hulls.interface.Vessel interface.
    name = "naval"
    source = SOURCE
    speed_range = SPEED_RANGE
    deck_point = (-3.38, -5.0)  # on the centreline at the CG's station (the origin is 3.38 m forward), 5 m up

    @property
    def length(self) -> float:
        return self.Lpp

    @property
    def displacement(self) -> float:
        return self.disp

    def default_rudder(self) -> Rudder:
        """The default rudder (2 m^2, lift slope 3.09, stall at 23 deg)."""
        return Rudder()

    def machinery(self) -> dict:
        """25 deg, 20 deg/s and a 0.1 s servo (thesis sec. 2.2.2 [Macovez2008])."""
        return {"max_angle": 25.0 * DEG, "max_rate": 20.0 * DEG, "time_constant": 0.1}

    def simulation_rhs(self, rudder: Rudder, speed: float):
        """``(x0, f)`` over ``[u, v, p, r, phi, psi]`` with the rudder forces and the thrust holding ``speed``."""
        f4 = hull_rhs(self, rudder, PropellerThrust.for_speed(self, speed).thrust)

        def f(state, delta, Y, K, N):
            u, v, p, r, phi, _ = state
            ud, vd, pd, rd = f4(u, v, p, r, phi, delta, Y, K, N)
            return ud, vd, pd, rd, p, r

        return np.array([speed, 0.0, 0.0, 0.0, 0.0, 0.0]), f

    def lateral_rhs(self, rudder: Rudder, speed: float):
        """``[v, p, r, phi, psi]'`` at surge speed ``speed`` (the surge equation decouples to first order)."""
        f4 = hull_rhs(self, rudder, 0.0)

        def f(x, delta, tau):
            v, p, r, phi, _ = x
            _, vd, pd, rd = f4(speed, v, p, r, phi, delta, tau[0], tau[1], tau[2])
            return np.array([vd, pd, rd, p, r])

        return f

    def wave_gain(self, rudder: Rudder, speed: float, heading: float, omega) -> np.ndarray:
        """``[Y, K, N]`` per metre of wave amplitude from the MSS force RAO table (``ForceRAO``)."""
        return load_force_rao().gain(speed, heading, omega, LATERAL)

    @property
    def m(self) -> float:
        """Mass ``rho * disp`` in kg."""
        return self.rho * self.disp

    @property
    def Xvr(self) -> float:
        return self.Xvr_factor * self.m

    @property
    def Kphiphiphi(self) -> float:
        return self.Kphiphiphi_factor * self.m * self.g

    @property
    def restoring(self) -> float:
        """Linear roll restoring coefficient ``rho g disp GM`` in N m/rad."""
        return self.rho * self.g * self.disp * self.GM

    @property
    def mass_matrix(self) -> np.ndarray:
        """3x3 mass matrix over (v, p, r), thesis eq. 2.3 (rows sway, roll, yaw; not symmetric)."""
        m = self.m
        return np.array(
            [
                [m - self.Yvd, -(m * self.zG + self.Ypd), m * self.xG - self.Yrd],
                [-(m * self.zG + self.Kvd), self.Ixx - self.Kpd, -self.Krd],
                [m * self.xG - self.Nvd, -self.Npd, self.Izz - self.Nrd],
            ]
        )

    @property
    def mass_matrix_inverse(self) -> np.ndarray:
        return self._Minv.copy()

    def forces(self, x, tau) -> np.ndarray:
        """Right-hand sides ``[F1, F2, F4, F6]`` of MSS ``navalvessel.m``, vectorised over trailing axes.

        Parameters
        ----------
        x : array_like, shape (6, ...)
            States ``[u, v, p, r, phi, psi]``.
        tau : array_like, shape (4, ...)
            External forces ``[X, Y, K, N]``.
        """
        u, v, p, r, phi = x[0], x[1], x[2], x[3], x[4]
        X, Y, K, N = tau[0], tau[1], tau[2], tau[3]
        m = self.m
        a = np.abs(u)
        av, ar, ap = np.abs(v), np.abs(r), np.abs(p)
        auv, aur = np.abs(u * v), np.abs(u * r)
        F1 = self.Xuu * u * a + self.Xvr * v * r + m * (v * r + self.xG * r * r - self.zG * p * r) + X
        F2 = (
            self.Yuv * a * v + self.Yur * u * r + self.Yvv * v * av + self.Yvr * v * ar + self.Yrv * r * av
            + self.Yphiuv * phi * auv + self.Yphiur * phi * aur + self.Yphiuu * phi * u * u - m * u * r + Y
        )
        F4 = (
            self.Kuv * a * v + self.Kur * u * r + self.Kvv * v * av + self.Kvr * v * ar + self.Krv * r * av
            + self.Kphiuv * phi * auv + self.Kphiur * phi * aur + self.Kphiuu * phi * u * u
            + self.Kup * a * p + self.Kpp * p * ap + self.Kp * p + self.Kphiphiphi * phi**3
            - self.restoring * phi + m * self.zG * u * r + K
        )
        F6 = (
            self.Nuv * a * v + self.Nur * a * r + self.Nrr * r * ar + self.Nrv * r * av
            + self.Nphiuv * phi * auv + self.Nphiur * phi * u * ar + self.Nphiuu * phi * u * a
            - m * self.xG * u * r + N
        )
        return np.array([F1, F2, F4, F6])

    def derivatives(self, x, tau) -> np.ndarray:
        """State derivative ``dx/dt`` of the bare hull (thesis eq. 2.2 [Macovez2008]).

        Parameters
        ----------
        x : array_like, shape (6,)
            ``[u, v, p, r, phi, psi]`` in m/s, m/s, rad/s, rad/s, rad, rad.
        tau : array_like, shape (4,)
            ``[X, Y, K, N]`` in N, N, N m, N m.

        Returns
        -------
        numpy.ndarray, shape (6,)
            ``[u', v', p', r', phi', psi']``.

        Raises
        ------
        ValueError
            If ``x`` or ``tau`` has the wrong shape or a non-finite entry.
        """
        x = _check_vector("x", x, 6)
        tau = _check_vector("tau", tau, 4)
        return self.derivatives_many(x, tau)

    def derivatives_many(self, x, tau) -> np.ndarray:
        """``derivatives`` over many states at once: ``x`` (6, n), ``tau`` (4, n), no input checks.

        This is the hot path of the simulator, so it trusts its caller.
        """
        F = self.forces(x, tau)
        udot = F[0] / (self.m - self.Xud)
        vpr = np.tensordot(self._Minv, F[1:], axes=(1, 0))
        return np.array([udot, vpr[0], vpr[1], vpr[2], x[2], x[3]])


@dataclass(frozen=True)
class PropellerThrust:
    """Constant propeller thrust that balances the calm-water surge resistance at a service speed.

    ``X_prop = -Xuu * U0 * |U0|`` (the calm-water resistance), so the bare hull sailing straight at ``U0``
    is in equilibrium, and rudder drag slows the ship a little, as the thesis observes.
    """

    thrust: float

    def __post_init__(self) -> None:
        if not math.isfinite(self.thrust):
            raise ValueError(f"PropellerThrust.thrust must be finite, got {self.thrust}")

    @classmethod
    def for_speed(cls, vessel: NavalVessel, speed: float) -> PropellerThrust:
        """The thrust that holds ``speed`` (m/s, > 0) in calm water with the rudder amidships."""
        if not (math.isfinite(speed) and speed > 0):
            raise ValueError(f"speed must be a positive finite number in m/s, got {speed}")
        return cls(thrust=-vessel.Xuu * speed * abs(speed))

    def tau(self) -> np.ndarray:
        """The thrust as an external-force vector ``[X, 0, 0, 0]``."""
        return np.array([self.thrust, 0.0, 0.0, 0.0])


def hull_rhs(vessel: NavalVessel, rudder: Rudder, thrust: float):
    """A fast scalar right-hand side ``f(u, v, p, r, phi, delta, Y, K, N) -> (u', v', p', r')``.

    Same equations as ``NavalVessel.derivatives`` with the rudder forces and a constant surge thrust,
    specialised to Python floats.
    """
    m = vessel.m
    xG, zG = vessel.xG, vessel.zG
    Xuu, Xvr = vessel.Xuu, vessel.Xvr
    Yuv, Yur, Yvv, Yvr, Yrv = vessel.Yuv, vessel.Yur, vessel.Yvv, vessel.Yvr, vessel.Yrv
    Yphiuv, Yphiur, Yphiuu = vessel.Yphiuv, vessel.Yphiur, vessel.Yphiuu
    Kuv, Kur, Kvv, Kvr, Krv = vessel.Kuv, vessel.Kur, vessel.Kvv, vessel.Kvr, vessel.Krv
    Kphiuv, Kphiur, Kphiuu = vessel.Kphiuv, vessel.Kphiur, vessel.Kphiuu
    Kup, Kpp, Kp, K3, restoring = vessel.Kup, vessel.Kpp, vessel.Kp, vessel.Kphiphiphi, vessel.restoring
    Nuv, Nur, Nrr, Nrv = vessel.Nuv, vessel.Nur, vessel.Nrr, vessel.Nrv
    Nphiuv, Nphiur, Nphiuu = vessel.Nphiuv, vessel.Nphiur, vessel.Nphiuu
    inv_mx = 1.0 / (m - vessel.Xud)
    (a11, a12, a13), (a21, a22, a23), (a31, a32, a33) = vessel.mass_matrix_inverse.tolist()
    q_coef = 0.5 * rudder.rho * rudder.area
    slope, stall = rudder.lift_slope, rudder.stall_angle
    cl_stall = slope * stall
    drop = rudder.stall == "drop"
    induced = 1.0 / (OSWALD * math.pi * rudder.aspect_ratio)
    cd0, zr, xr = rudder.cd0, rudder.roll_arm, rudder.yaw_arm

    def f(u, v, p, r, phi, delta, Y, K, N):
        ad = abs(delta)
        if ad <= stall:
            cl = slope * delta
        else:
            c = cl_stall * min(max(1.0 - 0.5 * (ad - stall) / STALL_DROP_ANGLE, 0.5), 1.0) if drop else cl_stall
            cl = c if delta > 0 else -c
        qd = q_coef * u * u
        lift = qd * cl
        a = abs(u)
        av, ar = abs(v), abs(r)
        auv, aur = abs(u * v), abs(u * r)
        F1 = Xuu * u * a + Xvr * v * r + m * (v * r + xG * r * r - zG * p * r) + thrust - qd * (cd0 + cl * cl * induced)
        F2 = (Yuv * a * v + Yur * u * r + Yvv * v * av + Yvr * v * ar + Yrv * r * av + Yphiuv * phi * auv
              + Yphiur * phi * aur + Yphiuu * phi * u * u - m * u * r + Y + lift)
        F4 = (Kuv * a * v + Kur * u * r + Kvv * v * av + Kvr * v * ar + Krv * r * av + Kphiuv * phi * auv
              + Kphiur * phi * aur + Kphiuu * phi * u * u + Kup * a * p + Kpp * p * abs(p) + Kp * p
              + K3 * phi * phi * phi - restoring * phi + m * zG * u * r + K - zr * lift)
        F6 = (Nuv * a * v + Nur * a * r + Nrr * r * ar + Nrv * r * av + Nphiuv * phi * auv + Nphiur * phi * u * ar
              + Nphiuu * phi * u * a - m * xG * u * r + N - xr * lift)
        return (F1 * inv_mx, a11 * F2 + a12 * F4 + a13 * F6, a21 * F2 + a22 * F4 + a23 * F6,
                a31 * F2 + a32 * F4 + a33 * F6)

    return f


DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
LATERAL = ("sway", "roll", "yaw")
_MIRROR_SIGN = {"surge": 1.0, "sway": -1.0, "heave": 1.0, "roll": -1.0, "pitch": 1.0, "yaw": -1.0}


@dataclass(frozen=True)
class ForceRAO:
    """The force RAO table on its grid.

    Attributes
    ----------
    speeds : ndarray (5,)
        Ship speeds (m/s).
    headings : ndarray (12,)
        Physical headings (rad), 0 following to pi head.
    omegas : ndarray (40,)
        Absolute wave frequencies (rad/s).
    values : ndarray (6, 5, 12, 40) complex
        ``amp exp(j phase)`` per DOF, speed, heading, frequency.
    """

    speeds: np.ndarray
    headings: np.ndarray
    omegas: np.ndarray
    values: np.ndarray

    def _check(self, speed: float, heading: float) -> tuple[float, float, float]:
        speed = float(speed)
        if not (math.isfinite(speed) and self.speeds[0] <= speed <= self.speeds[-1] + 1e-9):
            raise ValueError(
                f"speed must lie in the RAO table's range [{self.speeds[0]:g}, {self.speeds[-1]:g}] m/s, "
                f"got {speed}"
            )
        heading = check_heading(heading)
        if heading > math.pi:
            return speed, 2.0 * math.pi - heading, -1.0
        return speed, heading, 1.0

    def gain(self, speed: float, heading: float, omega, dofs=LATERAL) -> np.ndarray:
        """Complex force per metre of wave amplitude, shape ``(len(dofs),) + omega.shape``.

        Parameters
        ----------
        speed : float
            Ship speed (m/s) within the table's range [0, 8.74556] (0-17 kn).
        heading : float
            ``chi`` (rad) in [0, 2 pi), from the stern.
        omega : array_like
            Absolute wave frequencies (rad/s, >= 0).
        dofs : sequence of str
            Degrees of freedom to return, from ``DOFS``.
        """
        speed, chi, mirror = self._check(speed, heading)
        w = np.asarray(omega, dtype=float)
        if np.any(~np.isfinite(w)) or np.any(w < 0):
            raise ValueError("omega must be finite and >= 0")
        idx = [DOFS.index(d) for d in dofs]
        table = self.values[idx]
        i = int(np.clip(np.searchsorted(self.speeds, speed) - 1, 0, self.speeds.size - 2))
        fs = (speed - self.speeds[i]) / (self.speeds[i + 1] - self.speeds[i])
        j = int(np.clip(np.searchsorted(self.headings, chi) - 1, 0, self.headings.size - 2))
        fh = (chi - self.headings[j]) / (self.headings[j + 1] - self.headings[j])
        plane = (
            (1 - fs) * (1 - fh) * table[:, i, j] + fs * (1 - fh) * table[:, i + 1, j]
            + (1 - fs) * fh * table[:, i, j + 1] + fs * fh * table[:, i + 1, j + 1]
        )
        wc = np.clip(w, self.omegas[0], self.omegas[-1])
        flat = wc.ravel()
        out = np.array([np.interp(flat, self.omegas, p.real) + 1j * np.interp(flat, self.omegas, p.imag)
                        for p in plane]).reshape((len(idx),) + w.shape)
        # The max keeps the upper taper at 1 inside the table and never divides by w = 0.
        taper = np.where(w < self.omegas[0], w / self.omegas[0],
                         (self.omegas[-1] / np.maximum(w, self.omegas[-1])) ** 2)
        signs = np.array([_MIRROR_SIGN[d] if mirror < 0 else 1.0 for d in dofs])
        return out * taper * signs.reshape((-1,) + (1,) * w.ndim)


@lru_cache(maxsize=1)
def load_force_rao() -> ForceRAO:
    """Load the packaged force RAO table (cached; see ``plant/hulls/data/README.md`` for source and licence)."""
    text = resources.files("plant.hulls").joinpath("data/navalvessel_force_rao.csv").read_text()
    rows = list(csv.reader(text.splitlines()))
    header, rows = rows[0], rows[1:]
    col = {name: k for k, name in enumerate(header)}
    speed = np.array([float(r[col["speed_m_s"]]) for r in rows])
    heading = np.array([float(r[col["heading_deg"]]) for r in rows])
    omega = np.array([float(r[col["omega_rad_s"]]) for r in rows])
    amp = np.array([float(r[col["amplitude"]]) for r in rows])
    phase = np.array([float(r[col["phase_rad"]]) for r in rows])
    dof = np.array([DOFS.index(r[col["dof"]]) for r in rows])
    speeds, headings, omegas = np.unique(speed), np.unique(heading), np.unique(omega)
    values = np.full((6, speeds.size, headings.size, omegas.size), np.nan, dtype=complex)
    values[dof, np.searchsorted(speeds, speed), np.searchsorted(headings, heading),
           np.searchsorted(omegas, omega)] = amp * np.exp(1j * phase)
    if np.isnan(values).any():
        raise ValueError("force RAO table is incomplete")
    return ForceRAO(speeds, headings * DEG, omegas, values)
