"""Checks of a hull on loading: is it a ship that rolls, steers and answers the rudder as ships do?

``check_vessel`` runs every check below on a ``plant.hulls.interface.Vessel`` at a speed and raises a
``ValueError`` naming the quantity, its value and the range expected when one fails; it returns the measured
values otherwise (``rrs vessels --check NAME`` prints them). The ranges are those of displacement ships, wide
enough for both built-in hulls (whose values are in the ``Returns`` section):

0. the data: GM is positive (a ship with GM <= 0 lists or capsizes; a linear hull would not notice); the steering
   machinery's ``max_angle`` lies in (0, ``MAX_RUDDER_ANGLE`` = pi/2 rad] and ``max_rate`` in (0,
   ``MAX_RUDDER_RATE`` = 1 rad/s] (57 deg/s: steering gears turn at 2-20 deg/s, so a larger number is degrees
   given as radians; a 35 deg rudder given as 35 would read 2005 deg) with a ``time_constant`` in [0,
   ``MAX_SERVO_TIME`` = 10 s] (servos answer in 0.1-2 s; 300 is milliseconds); the top of ``speed_range`` is at a
   Froude number ``U / sqrt(g L)`` of at most ``MAX_FROUDE`` = 1 (beyond it a hull planes; a range in knots reads
   1.94 times too fast); a rudder's ``area`` (where it has one) is at most ``MAX_RUDDER_AREA_RATIO`` = 0.25 of
   ``L T`` (ships' rudders are 1-6 % of it, the built-in hulls' 1.7 and 2.2 %, small fast craft's up to about
   15 %: a larger one is cm^2 given as m^2); ``wave_gain`` returns a complex ``(3, n)`` array for ``n``
   frequencies;
1. trim: in calm water with the rudder amidships the simulated ship holds the speed (surge acceleration at the
   trim state below 0.01 m/s^2 - the naval vessel's thrust balances the bare hull, so its rudder's drag
   decelerates it by 0.001 m/s^2 - and the speed after 100 s within 1 %);
2. roll mode (``plant.hulls.linearize.roll_mode``): natural period 2-60 s, damping ratio 0.005-0.5;
3. rudder-to-roll step: the inverse response of a rudder below the centre of gravity - the first heel
   (after 2 s) is opposite to the heel of the steady turn (after a tenth of the slowest real mode's time
   constant, at most 60 s, and at least four roll periods: the step response of ``lateral_model``'s
   ``[v, p, r, phi]`` block);
4. the linearisation is stabilisable by the rudder (PBH test on every eigenvalue with ``Re >= 0``, rank
   tolerance ``1e-9 max(1, max |A_ij|)``);
5. long waves: the roll in beam waves at a quarter of the roll natural frequency, divided by the wave slope
   ``k zeta``, lies in 0.5-3 (a ship follows the slope of a long wave: 1 / (1 - 1/16) for a perfect follower;
   the naval vessel's 2.2 comes from its RAO table's sway force acting through the manoeuvring model's
   sway-roll coupling).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

from plant.hulls.interface import Vessel, check_protocol, check_speed, wave_gain
from plant.hulls.linearize import lateral_model, roll_mode

ROLL_PERIOD_RANGE = (2.0, 60.0)
ROLL_DAMPING_RANGE = (0.005, 0.5)
SLOPE_RATIO_RANGE = (0.5, 3.0)
MAX_RUDDER_ANGLE = math.pi / 2
MAX_RUDDER_RATE = 1.0
MAX_SERVO_TIME = 10.0
MAX_FROUDE = 1.0
MAX_RUDDER_AREA_RATIO = 0.25


def _fail(quantity: str, value: float, expected: str, vessel: Vessel, speed: float) -> None:
    raise ValueError(f"check_vessel({vessel.name}, {speed:g} m/s): {quantity} is {value:.6g}, expected {expected}")


def check_vessel(vessel: Vessel, rudder=None, speed: float | None = None) -> dict:
    """Check that ``vessel`` behaves as a ship at ``speed`` (m/s; default mid-range), or raise ``ValueError``.

    The checks are those of the module docstring (``help(plant.hulls.checks)``; on the API page it follows).

    Returns
    -------
    dict
        ``trim_acceleration`` (m/s^2), ``trim_speed_error`` (fraction), ``roll_period`` (s), ``roll_damping``,
        ``first_heel_deg_per_deg`` and ``steady_heel_deg_per_deg`` of the rudder step (roll per rudder angle
        after 2 s and in the turn), ``slope_ratio``. Naval vessel at 7.717 m/s: roll period 5.5 s, damping
        0.094, first and steady heel -0.15 and 0.24, slope ratio 2.2; container ship at 7 m/s: 29.0 s, 0.041,
        0.007 and -0.83, 0.84.

    Raises
    ------
    ValueError
        The first check that fails, with the quantity, its value and the expected range; or a ``vessel`` that
        does not implement ``plant.hulls.interface.Vessel``, or a speed outside its range.
    """
    check_protocol(vessel)
    rudder = vessel.default_rudder() if rudder is None else rudder
    speed = check_speed(vessel, 0.5 * sum(vessel.speed_range) if speed is None else speed)
    out: dict = {}
    _check_data(vessel, rudder, speed)

    x0, f = vessel.simulation_rhs(rudder, speed)
    acc = abs(f(tuple(x0), 0.0, 0.0, 0.0, 0.0)[0])
    out["trim_acceleration"] = float(acc)
    if not acc < 1e-2:
        _fail("the surge acceleration at the trim state (m/s^2)", acc, "below 0.01", vessel, speed)
    from plant.simulation import ShipSimulator

    _, final, _ = ShipSimulator(vessel, rudder, speed).run(None, 100.0)  # calm water, rudder amidships
    err = abs(final[0] - speed) / speed
    out["trim_speed_error"] = float(err)
    if not err < 0.01:
        _fail("the relative speed change over 100 s of calm-water trim", err, "below 0.01", vessel, speed)

    wn, zeta = roll_mode(vessel, rudder, speed)
    out["roll_period"], out["roll_damping"] = 2 * math.pi / wn, zeta
    lo, hi = ROLL_PERIOD_RANGE
    if not lo <= 2 * math.pi / wn <= hi:
        _fail("the natural roll period (s)", 2 * math.pi / wn, f"in [{lo:g}, {hi:g}]", vessel, speed)
    lo, hi = ROLL_DAMPING_RANGE
    if not lo <= zeta <= hi:
        _fail("the roll damping ratio", zeta, f"in [{lo:g}, {hi:g}]", vessel, speed)

    A, B, E = lateral_model(vessel, rudder, speed)
    A4, B4 = A[:4, :4], B[:4]
    ev = np.linalg.eigvals(A4)
    slow = [abs(e.real) for e in ev if abs(e.imag) < 1e-9 and e.real < 0]
    t_turn = min(60.0, 0.1 / min(slow)) if slow else 60.0
    first = float(linalg.expm(np.block([[A4, B4], [np.zeros((1, 5))]]) * 2.0)[3, 4])
    steady = float(linalg.expm(np.block([[A4, B4], [np.zeros((1, 5))]]) * max(t_turn, 4 * 2 * math.pi / wn))[3, 4])
    out["first_heel_deg_per_deg"], out["steady_heel_deg_per_deg"] = first, steady
    if not first * steady < 0:
        _fail("the product of the first (2 s) and the steady heel per rudder angle", first * steady,
              "negative: a rudder below the centre of gravity heels the ship first one way, then the other in the "
              "turn", vessel, speed)

    for lam in np.linalg.eigvals(A):
        if lam.real >= -1e-12:
            rank = np.linalg.matrix_rank(np.hstack([lam * np.eye(5) - A, B]), tol=1e-9 * max(1.0, np.abs(A).max()))
            if rank < 5:
                _fail("the PBH rank of (A, B) at an eigenvalue with Re >= 0", rank, "5 (stabilisable by the rudder)",
                      vessel, speed)

    w = 0.25 * wn
    g = vessel.g
    gain = wave_gain(vessel, rudder, speed, math.pi / 2, np.array([w]))[:, 0]
    x = np.linalg.solve(1j * w * np.eye(5) - A, E @ gain)
    ratio = float(abs(x[3]) / (w * w / g))
    out["slope_ratio"] = ratio
    lo, hi = SLOPE_RATIO_RANGE
    if not lo <= ratio <= hi:
        _fail(f"the beam-sea roll per wave slope at {w:.3g} rad/s", ratio, f"in [{lo:g}, {hi:g}]", vessel, speed)
    return out


def _check_data(vessel: Vessel, rudder, speed: float) -> None:
    """Check 0 of the module docstring: GM, the steering machinery's limits and the shape of the wave loads."""
    gm = float(vessel.GM)
    if not gm > 0:
        _fail("GM (m)", gm, "positive: a ship with GM <= 0 lists or capsizes (set GM, in m)", vessel, speed)
    mach = vessel.machinery()
    missing = [k for k in ("max_angle", "max_rate", "time_constant") if k not in mach]
    if missing:
        raise ValueError(f"check_vessel({vessel.name}): machinery() must return max_angle (rad), max_rate (rad/s) "
                         f"and time_constant (s), missing {missing}")
    for key, most, unit in (("max_angle", MAX_RUDDER_ANGLE, "rad"), ("max_rate", MAX_RUDDER_RATE, "rad/s")):
        value = float(mach[key])
        if not 0 < value <= most:
            _fail(f"machinery()['{key}'] ({unit})", value, f"in (0, {most:g}] {unit}: a larger value looks like "
                  f"degrees (give {unit}, e.g. math.radians(...))", vessel, speed)
    tau = float(mach["time_constant"])
    if not (math.isfinite(tau) and 0 <= tau <= MAX_SERVO_TIME):
        _fail("machinery()['time_constant'] (s)", tau, f"in [0, {MAX_SERVO_TIME:g}] s: steering servos answer in "
              "0.1-2 s, so a larger value looks like milliseconds (give seconds)", vessel, speed)
    lo, hi = (float(v) for v in vessel.speed_range)
    froude = hi / math.sqrt(float(vessel.g) * float(vessel.length))
    if not (0 <= lo < hi and froude <= MAX_FROUDE):
        _fail("the Froude number U / sqrt(g L) at the top of speed_range", froude,
              f"at most {MAX_FROUDE:g} with 0 <= low < high (got speed_range {vessel.speed_range} m/s, length "
              f"{vessel.length:g} m): beyond it a hull planes, and a range in knots reads 1.94 times too fast "
              "(give m/s)", vessel, speed)
    area = getattr(rudder, "area", None)
    if area is not None:
        ratio = float(area) / (float(vessel.length) * float(vessel.draught))
        if not ratio <= MAX_RUDDER_AREA_RATIO:
            _fail("rudder area / (L T)", ratio, f"at most {MAX_RUDDER_AREA_RATIO:g}: ships' rudders are 1-6 % of "
                  f"L T (small fast craft's up to 15 %), so an area of {float(area):g} looks like cm^2 (give m^2)",
                  vessel, speed)
    wave_gain(vessel, rudder, speed, math.pi / 2, np.array([0.3, 0.6, 0.9]))
