"""The checks of a hull on loading (plant.hulls.checks): the values ``check_vessel`` returns, each against an
independent computation on the built-in hulls and the template, and the speed range's Froude check at its top
(the other refusals of a user's mistakes: tests/test_user_hull.py)."""

import math
from dataclasses import replace

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from plant.hulls import LinearHull
from plant.hulls.checks import check_vessel
from plant.hulls.interface import load_vessel
from plant.hulls.linearize import lateral_model, roll_mode

HULLS = ["naval", "container", "template"]
# A stiff template hull (GM 5 m) at 1 m/s, whose yaw mode is so slow that a tenth of its time constant (49 s) is
# longer than four roll periods (20 s): the one hull here on which the steady heel's first rule binds.
STIFF = replace(LinearHull(), GM=5.0, speed_range=(1.0, 11.0))


def _hull(name):
    if name == "stiff":
        return STIFF, STIFF.rudder
    return (LinearHull(), LinearHull().rudder) if name == "template" else load_vessel(name)


@pytest.mark.parametrize("hull, speed", [(h, 7.0) for h in HULLS] + [("stiff", 1.0)])
def test_the_first_and_steady_heel_are_the_roll_of_the_rudder_step_response(hull, speed):
    """Check 3: ``first_heel_deg_per_deg`` is the roll angle 2 s after a unit rudder step and
    ``steady_heel_deg_per_deg`` the roll at a tenth of the slowest real mode's time constant (at most 60 s, at
    least four roll periods), both of the ``[v, p, r, phi]`` block of ``lateral_model`` integrated by scipy's
    ``solve_ivp`` (not the check's matrix exponential); opposite signs on every hull."""
    vessel, rudder = _hull(hull)
    A, B, _ = lateral_model(vessel, rudder, speed)
    A4, b4 = A[:4, :4], B[:4, 0]
    ev = np.linalg.eigvals(A4)
    real = [abs(e.real) for e in ev if abs(e.imag) < 1e-9 and e.real < 0]
    wn, _ = roll_mode(vessel, rudder, speed)
    t_steady = max(min(60.0, 0.1 / min(real)) if real else 60.0, 4 * 2 * math.pi / wn)
    assert (t_steady > 4 * 2 * math.pi / wn) == (hull == "stiff")
    sol = solve_ivp(lambda t, x: A4 @ x + b4, (0.0, t_steady), np.zeros(4), t_eval=[2.0, t_steady], rtol=1e-10,
                    atol=1e-13, method="DOP853")
    out = check_vessel(vessel, rudder, speed)
    assert out["first_heel_deg_per_deg"] == pytest.approx(sol.y[3, 0], rel=1e-6)
    assert out["steady_heel_deg_per_deg"] == pytest.approx(sol.y[3, 1], rel=1e-6)
    assert out["first_heel_deg_per_deg"] * out["steady_heel_deg_per_deg"] < 0


@pytest.mark.parametrize("hull", HULLS)
def test_the_long_wave_check_is_the_beam_sea_roll_per_wave_slope_at_a_quarter_of_the_roll_frequency(hull):
    """Check 5: ``slope_ratio`` is the roll amplitude in beam waves at ``w = omega_n / 4`` over the wave slope
    ``w^2 / g``, here by python-control's frequency response of the lateral model from the wave loads to the roll
    angle (not the check's own solve)."""
    vessel, rudder = _hull(hull)
    speed = 7.0
    wn, _ = roll_mode(vessel, rudder, speed)
    w = wn / 4
    A, _, E = lateral_model(vessel, rudder, speed)
    C = np.zeros((1, 5))
    C[0, 3] = 1.0
    H = np.asarray(control.ss(A, E, C, np.zeros((1, E.shape[1])))(1j * w))[0]
    roll = abs(H @ vessel.wave_gain(rudder, speed, math.pi / 2, np.array([w]))[:, 0])
    assert check_vessel(vessel, rudder, speed)["slope_ratio"] == pytest.approx(roll / (w * w / vessel.g), rel=1e-9)


@pytest.mark.parametrize("top, refused", [(35.0, True), (0.999, False)])
def test_the_froude_check_reads_the_top_of_the_speed_range(top, refused):
    """``check_vessel`` refuses a speed range whose top ``U`` has a Froude number ``U / sqrt(g L)`` above 1 (a
    range in knots reads 1.94 times too fast), named with that number, whatever its bottom: 35 m/s on the
    template's 90 m hull is Fn 1.18; a top at Fn 0.999 passes that check (the template warns of both, beyond
    its regressions' Fn 0.45)."""
    hull = LinearHull(name="t")
    fn_top = top if top < 1 else top / math.sqrt(9.81 * hull.length)
    speeds = (2.0, top * math.sqrt(9.81 * hull.length) if top < 1 else top)
    with pytest.warns(UserWarning, match=r"Froude number .* beyond 0.45 a displacement hull's regressions"):
        fast = LinearHull(name="t", speed_range=speeds)
    if refused:
        with pytest.raises(ValueError, match=rf"the Froude number U / sqrt\(g L\) at the top of speed_range is "
                                             rf"{fn_top:g}, expected at most 1"):
            check_vessel(fast, fast.rudder, 6.0)
    else:
        try:
            check_vessel(fast, fast.rudder, 6.0)
        except ValueError as exc:
            assert "Froude" not in str(exc)
