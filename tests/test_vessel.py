"""The naval vessel's hull and its linearisation (the rudder and its machinery: tests/test_rudder.py; the RAO
table: tests/test_naval.py)."""

import dataclasses

import numpy as np
import pytest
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
