"""The rudder and its steering machinery (plant.rudder): lift, drag and the stall by hand, the servo against a
numerical solution, the machinery's limits under any command, and the refusals at their boundaries."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from plant import Rudder, RudderMachinery
from plant.units import DEG


@settings(max_examples=200, deadline=None)
@given(
    commands=st.lists(st.one_of(st.floats(-2.0, 2.0), st.sampled_from([math.nan, math.inf, -math.inf])),
                      min_size=1, max_size=60),
    dts=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=60),
    T=st.floats(0.0, 2.0),
)
def test_machinery_never_exceeds_limits(commands, dts, T):
    mach = RudderMachinery(time_constant=T)
    prev = mach.delta
    for k, c in enumerate(commands):
        dt = dts[k % len(dts)]
        d = mach.advance(c, dt)
        assert abs(d) <= mach.max_angle + 1e-15
        assert abs(d - prev) <= mach.max_rate * dt + 1e-12
        prev = d


def test_machinery_follows_first_order_servo_when_rate_is_not_active():
    mach = RudderMachinery(time_constant=0.5, max_rate=100.0)
    mach.advance(1 * DEG, 0.5)
    assert mach.delta == pytest.approx(1 * DEG * (1 - math.exp(-1.0)), rel=1e-12)
    ideal = RudderMachinery(time_constant=0.0)
    ideal.advance(40 * DEG, 0.5)  # rate-limited ramp for 0.5 s
    assert ideal.delta == pytest.approx(10 * DEG)
    ideal.advance(40 * DEG, 10.0)
    assert ideal.delta == pytest.approx(25 * DEG)


@pytest.mark.parametrize("T, command, dt", [(0.1, 20 * DEG, 0.4), (1.0, 8 * DEG, 2.5), (0.5, -4 * DEG, 1.5),
                                             (1.0, -30 * DEG, 6.0), (0.3, 1 * DEG, 0.25)])
def test_machinery_matches_a_numerical_solution_of_the_servo(T, command, dt):
    """The closed-form step equals scipy's solution of delta' = sat_rate((sat_angle(c) - delta) / T) through
    the ramp, the knee and the exponential approach."""

    mach = RudderMachinery(time_constant=T, max_angle=25 * DEG, max_rate=5 * DEG)
    target = float(np.clip(command, -25 * DEG, 25 * DEG))
    rhs = lambda t, d: np.clip((target - d) / T, -5 * DEG, 5 * DEG)  # noqa: E731
    ref = solve_ivp(rhs, (0.0, dt), [0.0], rtol=1e-11, atol=1e-13, max_step=dt / 200).y[0, -1]
    assert mach.advance(command, dt) == pytest.approx(ref, abs=1e-9)


def test_lift_and_stall():
    rudder = Rudder()
    assert rudder.lift_coefficient(10 * DEG) == pytest.approx(3.09 * 10 * DEG)
    assert rudder.lift_coefficient(30 * DEG) == pytest.approx(3.09 * 23 * DEG)
    drop = Rudder(stall="drop")
    assert drop.lift_coefficient(33 * DEG) == pytest.approx(0.5 * 3.09 * 23 * DEG)
    f = rudder.forces(5 * DEG, 8.0)
    assert f[0] < 0 and f[1] > 0 and f[2] == pytest.approx(-2.61 * f[1]) and f[3] == pytest.approx(-19.82 * f[1])


def test_rudder_forces_by_hand():
    """The default rudder (2 m^2, span 2 m, chord 1 m: aspect ratio 2 x 2 / 1 = 4 with the hull as a mirror)
    at 0.3 rad and 7.7 m/s, by hand: q = 1/2 1025 7.7^2 2 = 60772.25 N, C_L = 3.09 x 0.3 = 0.927 (below the
    23 deg stall), lift 56335.9 N, drag q (0.0065 + 0.927^2 / (0.9 pi 4)) = 5012.6 N."""
    rudder = Rudder()
    assert rudder.aspect_ratio == 4.0
    q = 0.5 * 1025 * 7.7**2 * 2
    cl = 3.09 * 0.3
    drag = q * (0.0065 + cl**2 / (0.9 * math.pi * 4))
    assert drag == pytest.approx(5012.6, abs=0.1)
    X, Y, K, N = rudder.forces(0.3, 7.7)
    assert (X, Y) == (pytest.approx(-drag, rel=1e-12), pytest.approx(q * cl, rel=1e-12))
    assert (K, N) == (pytest.approx(-2.61 * q * cl, rel=1e-12), pytest.approx(-19.82 * q * cl, rel=1e-12))


def test_the_dropping_stall_halves_the_lift_over_the_documented_angle_and_holds_there():
    """stall="drop": C_L = a C_La up to the stall angle, then falls linearly to half the stall lift over
    STALL_DROP_ANGLE and stays at half beyond (by hand at the stall, a quarter, half, all and twice the drop
    angle past it, both signs); a stall angle at or past pi/2 (degrees given as radians) is refused."""
    from plant.rudder import STALL_DROP_ANGLE

    r = Rudder(stall="drop")
    cl_stall = r.lift_slope * r.stall_angle
    past = np.array([0.0, 0.25, 0.5, 1.0, 2.0])
    want = cl_stall * np.array([1.0, 0.875, 0.75, 0.5, 0.5])
    np.testing.assert_allclose(r.lift_coefficient(r.stall_angle + past * STALL_DROP_ANGLE), want, rtol=1e-12)
    np.testing.assert_allclose(r.lift_coefficient(-(r.stall_angle + past * STALL_DROP_ANGLE)), -want, rtol=1e-12)
    assert r.lift_coefficient(0.5 * r.stall_angle) == pytest.approx(0.5 * cl_stall)
    for bad in (math.pi / 2, 2.0, 23.0):
        with pytest.raises(ValueError, match="looks like degrees"):
            Rudder(stall_angle=bad)


def test_the_machinery_resets_amidships_by_default():
    from plant.rudder import RudderMachinery

    m = RudderMachinery()
    m.reset(0.2)
    m.advance(-0.3, 1.0)
    m.reset()
    assert m.delta == 0.0


@pytest.mark.parametrize("call, error, message", [
    (lambda: Rudder(stall="fall"), ValueError, r"Rudder.stall must be 'hold' or 'drop', got 'fall'"),
    (lambda: Rudder().forces(math.nan, 7.7), ValueError, r"Rudder.forces: delta and u must be finite"),
    (lambda: RudderMachinery(max_angle=0.0), ValueError, r"max_angle must be positive, got 0.0"),
    (lambda: RudderMachinery(time_constant=-0.1), ValueError, r"time_constant must be >= 0, got -0.1"),
    (lambda: RudderMachinery(delta=0.5), ValueError, r"delta must lie within \+-max_angle, got 0.5"),
])
def test_the_rudder_refuses_a_bad_argument_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", [
    lambda: RudderMachinery(time_constant=0.0),
    lambda: RudderMachinery(delta=RudderMachinery().max_angle),           # within +-max_angle, the ends included
])
def test_the_rudder_accepts_the_values_on_its_documented_boundaries(call):
    call()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_command_holds_the_rudder_where_it_is(bad):
    """``advance`` with a non-finite command holds the present angle (its docstring), for any ``dt``, and the
    next finite command moves on from there."""
    mach = RudderMachinery(time_constant=0.5)
    mach.advance(0.2, 5.0)
    held = mach.delta
    assert held == pytest.approx(0.2, abs=1e-4)
    assert mach.advance(bad, 0.25) == held and mach.advance(bad, 10.0) == held and mach.delta == held
    fresh = RudderMachinery(time_constant=0.5)
    fresh.delta = held
    assert mach.advance(0.0, 0.25) == fresh.advance(0.0, 0.25)
