"""Hull, rudder, machinery and linearisation (issue: package foundation and the naval-vessel plant)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from plant import (
    NavalVessel,
    PropellerThrust,
    Rudder,
    RudderMachinery,
    linear_matrices,
    linearize,
    rudder_to_roll,
    thesis_rudder_to_roll,
)
from plant.units import DEG

U0 = 8.0


def full_rhs(vessel, rudder, thrust, x6, delta):
    tau = thrust.tau() + rudder.forces(delta, x6[0])
    return vessel.derivatives(x6, tau)


def test_equilibrium_with_thrust_at_service_speed():
    vessel = NavalVessel()
    thrust = PropellerThrust.for_speed(vessel, U0)
    x = np.array([U0, 0, 0, 0, 0, 0.3])
    np.testing.assert_allclose(vessel.derivatives(x, thrust.tau()), 0.0, atol=1e-12)
    # With the rudder amidships only its profile drag remains: u' = -0.5 rho U^2 A CD0 / (m - Xud).
    rudder = Rudder()
    d = full_rhs(vessel, rudder, thrust, x, 0.0)
    expected = -0.5 * rudder.rho * U0**2 * rudder.area * rudder.cd0 / (vessel.m + 17400.0)
    assert d[0] == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(d[1:], 0.0, atol=1e-12)
    # Without thrust the ship decelerates at about 0.33 m/s^2 (MSS navalvessel.m without thrust).
    assert vessel.derivatives(x, np.zeros(4))[0] == pytest.approx(-0.3306, abs=5e-4)


@pytest.mark.parametrize("rudder", [Rudder(), Rudder.table_2_1()])
@pytest.mark.parametrize("speed", [5.0, 7.717, 8.0])
def test_linearisation_matches_central_difference_jacobian(rudder, speed):
    vessel = NavalVessel()
    thrust = PropellerThrust.for_speed(vessel, speed)
    A, B = linear_matrices(vessel, rudder, speed)

    def f(z, delta):
        return full_rhs(vessel, rudder, thrust, np.concatenate(([speed], z)), delta)[1:]

    J = np.zeros((5, 5))
    for k in range(5):
        # v|v| and p|p| make the difference quotient biased by h itself, so h must be small.
        h = 1e-8
        e = np.zeros(5)
        e[k] = h
        J[:, k] = (f(e, 0.0) - f(-e, 0.0)) / (2 * h)
    h = 1e-8
    Jb = (f(np.zeros(5), h) - f(np.zeros(5), -h)) / (2 * h)
    scale = np.abs(A).max()
    assert np.abs(J - A).max() / scale < 1e-6
    assert np.abs(Jb - B[:, 0]).max() / np.abs(B).max() < 1e-6


def test_hull_poles_at_8ms():
    A, _ = linear_matrices(NavalVessel(), Rudder(), 8.0)
    ev = np.linalg.eigvals(A)
    real = np.sort(ev[np.abs(ev.imag) < 1e-9].real)
    assert real[0] == pytest.approx(-0.4403, rel=5e-3)
    assert real[1] == pytest.approx(-0.0415, rel=5e-3)
    assert real[2] == pytest.approx(0.0, abs=1e-12)  # heading integrator
    pair = ev[ev.imag > 1e-9][0]
    assert abs(pair) == pytest.approx(1.1445, rel=5e-3)
    assert -pair.real / abs(pair) == pytest.approx(0.0947, rel=5e-3)


def test_rudder_to_roll_zeros():
    z = np.sort(rudder_to_roll(NavalVessel(), Rudder(), 8.0).zeros().real)
    assert z[0] == pytest.approx(-0.36, abs=0.01)
    assert z[1] == pytest.approx(0.18, abs=0.01)
    z21 = np.sort(rudder_to_roll(NavalVessel(), Rudder.table_2_1(), 8.0).zeros().real)
    assert z21[1] == pytest.approx(0.43, abs=0.01)


def test_thesis_model_eq_2_13():
    G = thesis_rudder_to_roll()
    np.testing.assert_allclose(np.sort(G.zeros().real), [-0.3493, 0.1808], rtol=1e-12)
    poles = G.poles()
    np.testing.assert_allclose(np.sort(poles[np.abs(poles.imag) < 1e-9].real), [-0.4387, -0.04306], rtol=1e-12)
    assert abs(poles[poles.imag > 0][0]) ** 2 == pytest.approx(1.074, rel=1e-12)
    # The printed real-pole residues of eq. 2.16 follow from the printed coefficients.
    num, den = G.num[0][0], G.den[0][0]
    for p, r in ((-0.04306, 0.0216), (-0.4387, 0.0157)):
        res = np.polyval(num, p) / np.polyval(np.polyder(den), p)
        assert res == pytest.approx(r, abs=6e-4)


def test_linearize_statespace_outputs():
    sys = linearize(NavalVessel(), Rudder(), 8.0)
    assert sys.nstates == 5 and sys.noutputs == 4 and sys.ninputs == 1
    assert sys.output_labels == ["p", "r", "phi", "psi"]


def test_positive_rudder_nonminimum_phase_heel_and_turn():
    vessel, rudder = NavalVessel(), Rudder()
    thrust = PropellerThrust.for_speed(vessel, U0)
    delta = 10 * DEG
    sol = solve_ivp(lambda t, x: full_rhs(vessel, rudder, thrust, x, delta), (0, 120),
                    np.array([U0, 0, 0, 0, 0, 0]), max_step=0.05, rtol=1e-8, atol=1e-10)
    phi, r = sol.y[4], sol.y[3]
    early = sol.t < 3.0
    assert phi[early].min() < -1e-4  # first heels to port (opposite direction)
    assert phi[-1] > 0  # steady heel to starboard
    assert r[-1] < 0  # turning to port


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
    from scipy.integrate import solve_ivp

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


def test_bad_input_raises_clear_errors():
    vessel = NavalVessel()
    with pytest.raises(ValueError, match="x must have shape"):
        vessel.derivatives(np.zeros(5), np.zeros(4))
    with pytest.raises(ValueError, match="tau must be finite"):
        vessel.derivatives(np.zeros(6), [0, np.nan, 0, 0])
    with pytest.raises(ValueError, match="Ixx must be positive"):
        dataclasses.replace(vessel, Ixx=-1.0)
    with pytest.raises(ValueError, match="speed"):
        linearize(vessel, Rudder(), 0.0)
    with pytest.raises(ValueError, match="area"):
        Rudder(area=0.0)
    with pytest.raises(ValueError, match="max_rate"):
        RudderMachinery(max_rate=0.0)
    variant = dataclasses.replace(vessel, Kp=-6e5)
    assert variant.Kp == -6e5 and vessel.Kp == -5e5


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


def test_the_cached_linearisation_is_the_callers_own_copy():
    """``lateral_model`` caches per (hull, rudder, speed): a caller that writes into the matrices it got (as a
    design study might) leaves the next caller's untouched."""
    from plant.hulls.linearize import lateral_model

    first = lateral_model(NavalVessel(), Rudder(), 7.717)
    kept = [m.copy() for m in first]
    for m in first:
        m[...] = 0.0
    for m, want in zip(lateral_model(NavalVessel(), Rudder(), 7.717), kept, strict=True):
        np.testing.assert_array_equal(m, want)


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


@pytest.mark.parametrize("speed", [5.0, 7.717])
def test_the_state_space_measures_p_r_phi_psi_and_the_authority_is_the_roll_tf_at_resonance(speed):
    """``linearize``'s outputs select ``[p, r, phi, psi]`` from ``[v, p, r, phi, psi]``; ``rudder_authority`` is
    ``|phi / delta|`` of ``rudder_to_roll`` (python-control's transfer function, a second path) at the roll
    mode's natural frequency ``j omega_n``."""
    from plant.hulls.linearize import linearize, roll_mode, rudder_authority, rudder_to_roll

    vessel, rudder = NavalVessel(), Rudder()
    ss = linearize(vessel, rudder, speed)
    np.testing.assert_array_equal(ss.C, np.eye(5)[1:])
    np.testing.assert_array_equal(ss.D, np.zeros((4, 1)))
    wn, _ = roll_mode(vessel, rudder, speed)
    tf = rudder_to_roll(vessel, rudder, speed)
    assert rudder_authority(vessel, rudder, speed) == pytest.approx(abs(complex(tf(1j * wn))), rel=1e-9)


@pytest.mark.parametrize("hull, speed", [("naval", 4.0), ("naval", 7.717), ("container", 7.0), ("template", 7.0)])
def test_the_roll_mode_is_an_eigenvalue_of_the_linearisation_rebuilt_from_its_frequency_and_damping(hull, speed):
    """``roll_mode``'s ``(omega_n, zeta)`` rebuilt as ``omega_n (-zeta + j sqrt(1 - zeta^2))`` is an eigenvalue
    of the sway-roll-yaw matrix (scipy's ``eigvals``) to 1e-9 of its modulus, the one whose eigenvector leans
    most on the roll angle (the naval vessel: its 5.5 s period, lightly damped)."""
    from scipy.linalg import eig

    from plant.hulls.container import ContainerShip
    from plant.hulls.linearize import lateral_model, roll_mode
    from plant.hulls.template import LinearHull

    vessel = {"naval": NavalVessel, "container": ContainerShip, "template": LinearHull}[hull]()
    rudder = vessel.default_rudder()
    wn, zeta = roll_mode(vessel, rudder, speed)
    assert 0 < zeta < 1
    lam = wn * complex(-zeta, math.sqrt(1 - zeta * zeta))
    values, vectors = eig(lateral_model(vessel, rudder, speed)[0][:4, :4])
    k = int(np.argmin(np.abs(values - lam)))
    assert abs(values[k] - lam) <= 1e-9 * abs(lam)
    share = np.abs(vectors[3]) / np.linalg.norm(vectors, axis=0)
    assert share[k] == share.max()
    if hull == "naval":
        assert 5.4 < 2 * math.pi / wn < 5.6 and zeta < 0.2


@pytest.mark.parametrize("name", ["Kp", "Kpp", "Kup", "Nrr", "Xuu"])
def test_a_damping_derivative_that_feeds_energy_in_is_refused_and_zero_is_taken(name):
    """A damping derivative must be <= 0: the smallest positive value is refused, naming it; 0 is taken."""
    with pytest.raises(ValueError, match=rf"NavalVessel.{name} must be <= 0 \(a damping derivative\)"):
        dataclasses.replace(NavalVessel(), **{name: 5e-324})
    assert getattr(dataclasses.replace(NavalVessel(), **{name: 0.0}), name) == 0.0


@pytest.mark.parametrize("name", ["rho", "g", "disp", "Ixx", "Izz", "GM", "Lpp", "beam", "draught", "U_nominal"])
def test_a_size_or_constant_that_is_not_positive_is_refused(name):
    """The sizes, inertias and constants must be positive: 0 is refused, naming it; a NaN anywhere too."""
    with pytest.raises(ValueError, match=rf"NavalVessel.{name} must be positive, got 0"):
        dataclasses.replace(NavalVessel(), **{name: 0.0})
    with pytest.raises(ValueError, match=rf"NavalVessel.{name} must be finite, got nan"):
        dataclasses.replace(NavalVessel(), **{name: float("nan")})


def _rudder_refusals():
    from plant.rudder import Rudder, RudderMachinery

    refused = [
        (lambda: Rudder(stall="fall"), ValueError, r"Rudder.stall must be 'hold' or 'drop', got 'fall'"),
        (lambda: Rudder().forces(math.nan, 7.7), ValueError, r"Rudder.forces: delta and u must be finite"),
        (lambda: RudderMachinery(max_angle=0.0), ValueError, r"max_angle must be positive, got 0.0"),
        (lambda: RudderMachinery(time_constant=-0.1), ValueError, r"time_constant must be >= 0, got -0.1"),
        (lambda: RudderMachinery(delta=0.5), ValueError, r"delta must lie within \+-max_angle, got 0.5"),
    ]
    accepted = [
        lambda: RudderMachinery(time_constant=0.0),
        lambda: RudderMachinery(delta=RudderMachinery().max_angle),       # within +-max_angle, the ends included
    ]
    return refused, accepted


@pytest.mark.parametrize("call, error, message", _rudder_refusals()[0])
def test_the_rudder_refuses_a_bad_argument_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", _rudder_refusals()[1])
def test_the_rudder_accepts_the_values_on_its_documented_boundaries(call):
    call()
