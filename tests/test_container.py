"""The Son & Nomoto container ship (plant.hulls.container, a port of MSS container.m) and numerical linearisation.

References: the linear Son & Nomoto model that MSS gives at 7 m/s (``Lcontainer.m``, Fossen 2021 appendix D
eq. D.13: nondimensional M, N, G, b, typed in here), the model's published facts (trim about 67 rpm at 7 m/s, roll
period
about 29 s, a right-half-plane rudder-to-roll zero near +0.19 rad/s), and for the naval vessel its analytic
linearisation (thesis eq. 2.9, written out here from the first-order terms of its equations).
"""

import math

import numpy as np
import pytest
from scipy import signal

from plant import NavalVessel, Rudder, lateral_model, linearize
from plant.hulls.container import ContainerRudder, ContainerShip
from plant.units import DEG

L, U = 175.0, 7.0


def mss_linear_model() -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` over ``[v, p, r, phi, psi]`` of MSS Lcontainer.m: ``T M T^-1 nu' + (U/L) T N T^-1 nu
    + (U/L)^2 T G T^-1 eta = (U^2/L) T b delta`` with ``nu = [v, r, p]``, ``eta = [y, psi, phi]``."""
    T, Ti = np.diag([1, 1 / L, 1 / L]), np.diag([1, L, L])
    M = np.array([[0.01497, 0.0003525, -0.0002205], [0.0003525, 0.000875, 0], [-0.0002205, 0, 0.0000210]])
    N = np.array([[0.012035, 0.00522, 0], [0.0038436, 0.00243, -0.000213], [-0.000314, 0.0000692, 0.0000075]])
    G = np.array([[0, 0, 0.0000704], [0, 0, 0.0001468], [0, 0, 0.0004966]])
    b = np.array([-0.002578, 0.00126, 0.0000855])
    Mi = np.linalg.inv(T @ M @ Ti)
    damping, restoring = -Mi @ ((U / L) * T @ N @ Ti), -Mi @ ((U / L) ** 2 * T @ G @ Ti)
    order = [0, 2, 1]  # nu = [v, r, p] -> [v, p, r]
    A = np.zeros((5, 5))
    A[:3, :3] = damping[np.ix_(order, order)]
    A[:3, 3], A[:3, 4] = restoring[order, 2], restoring[order, 1]
    A[3, 1] = A[4, 2] = 1.0
    B = np.zeros((5, 1))
    B[:3, 0] = (Mi @ ((U**2 / L) * T @ b))[order]
    return A, B


def rudder_to_roll_roots(A, B) -> tuple[np.ndarray, np.ndarray]:
    """Zeros and poles of phi / delta (psi, which phi does not see, dropped)."""
    num, den = signal.ss2tf(A[:4, :4], B[:4], np.array([[0, 0, 0, 1.0]]), np.zeros((1, 1)))
    num = np.trim_zeros(np.where(np.abs(num[0]) < 1e-12 * np.abs(num[0]).max(), 0.0, num[0]), "f")
    return np.sort_complex(np.roots(num)), np.sort_complex(np.roots(den))


@pytest.fixture(scope="module")
def linear():
    ship = ContainerShip()
    n = ship.trim(U)
    A, B, _ = lateral_model(ship, ContainerRudder(), U)
    return n, A, B


def test_trim_at_7_m_s_needs_about_67_rpm(linear):
    n, _, _ = linear
    assert n == pytest.approx(67.0, abs=0.5)
    x = np.zeros(10)
    x[0], x[9] = U, n
    d = ContainerShip().derivatives(x, [0.0, n])
    assert abs(d[[0, 1, 2, 5, 6, 7, 8, 9]]).max() < 1e-10 and d[3] == pytest.approx(U)


def test_linearisation_matches_the_linear_son_nomoto_model_of_mss(linear):
    """Roll pair and fast real pole within 1 %, the slow sway-yaw pole within 10 %, zeros within 5 %."""
    _, A, B = linear
    zeros, poles = rudder_to_roll_roots(A, B)
    ref_zeros, ref_poles = rudder_to_roll_roots(*mss_linear_model())
    pair, ref_pair = poles[np.abs(poles.imag) > 0], ref_poles[np.abs(ref_poles.imag) > 0]
    np.testing.assert_allclose(np.abs(pair), np.abs(ref_pair), rtol=0.01)
    np.testing.assert_allclose(-pair.real / np.abs(pair), -ref_pair.real / np.abs(ref_pair), rtol=0.02)
    real, ref_real = np.sort(poles[poles.imag == 0].real), np.sort(ref_poles[ref_poles.imag == 0].real)
    assert real[0] == pytest.approx(ref_real[0], rel=0.01) and real[1] == pytest.approx(ref_real[1], rel=0.10)
    np.testing.assert_allclose(np.sort(zeros.real), np.sort(ref_zeros.real), rtol=0.05)


def test_roll_period_29_s_and_non_minimum_phase_roll(linear):
    _, A, B = linear
    zeros, poles = rudder_to_roll_roots(A, B)
    wn = np.abs(poles[np.abs(poles.imag) > 0][0])
    assert 2 * math.pi / wn == pytest.approx(29.0, abs=1.0)
    assert np.max(zeros.real) == pytest.approx(0.19, abs=0.01)


def test_rudder_and_shaft_limits_are_the_machinery_s():
    ship = ContainerShip()
    n = ship.trim(U)
    x = np.zeros(10)
    x[0], x[9] = U, n
    # A 30 deg command drives the rudder at the 5 deg/s rate limit toward the 10 deg stop; the 1 s servo below.
    assert ship.derivatives(x, [30 * DEG, n])[8] == pytest.approx(5 * DEG)
    x[8] = 9.0 * DEG
    assert ship.derivatives(x, [30 * DEG, n])[8] == pytest.approx(1.0 * DEG)
    with pytest.raises(ValueError, match="speed"):
        ship.derivatives(np.zeros(10), [0.0, n])
    with pytest.raises(ValueError, match="no shaft speed"):
        ship.trim(30.0)


def analytic_naval_matrices(vessel: NavalVessel, rudder: Rudder, U: float):
    """``(A, B, E)`` of thesis eq. 2.9 from the first-order terms of the naval vessel's equations (MSS
    navalvessel.m): ``A = [M^-1 F; rows phi' = p, psi' = r]``, ``B = M^-1 G``, ``E = [M^-1; 0; 0]``."""
    a, m = abs(U), vessel.m
    F = np.array([
        [vessel.Yuv * a, 0.0, vessel.Yur * U - m * U, vessel.Yphiuu * U * U],
        [vessel.Kuv * a, vessel.Kup * a + vessel.Kp, vessel.Kur * U + m * vessel.zG * U,
         vessel.Kphiuu * U * U - vessel.restoring],
        [vessel.Nuv * a, 0.0, vessel.Nur * a - m * vessel.xG * U, vessel.Nphiuu * U * a],
    ])
    Minv = np.linalg.inv(vessel.mass_matrix)
    G = rudder.lift_gradient(U) * np.array([1.0, -rudder.roll_arm, -rudder.yaw_arm])
    A = np.zeros((5, 5))
    A[:3, :4] = Minv @ F
    A[3, 1] = A[4, 2] = 1.0
    B = np.zeros((5, 1))
    B[:3, 0] = Minv @ G
    E = np.zeros((5, 3))
    E[:3] = Minv
    return A, B, E


@pytest.mark.parametrize("speed", [4.0, 7.717, 8.0])
def test_numerical_linearisation_of_the_naval_vessel_equals_the_analytic_one(speed):
    """The package's linearisation (central differences of the hull's own right-hand side, rudder and load
    inputs) against thesis eq. 2.9 written out, at 1e-6 of each matrix's largest entry."""
    vessel, rudder = NavalVessel(), Rudder()
    A_num, B_num, E_num = lateral_model(vessel, rudder, speed)
    A, B, E = analytic_naval_matrices(vessel, rudder, speed)
    np.testing.assert_allclose(A_num, A, rtol=0, atol=1e-6 * np.abs(A).max())
    np.testing.assert_allclose(B_num, B, rtol=0, atol=1e-6 * np.abs(B).max())
    np.testing.assert_allclose(E_num, E, rtol=0, atol=1e-6 * np.abs(E).max())
    ss = linearize(vessel, rudder, speed)
    assert ss.ninputs == 1 and ss.noutputs == 4
    np.testing.assert_allclose(ss.A, A_num)


def test_container_pipeline_needs_the_servo_in_its_model():
    """On S1 (seed 0) the RHC with the 1 s servo in its prediction model reduces the roll within the container's
    own 10 deg / 5 deg/s bounds, and by more than the same controller predicting with the command as the rudder
    angle (59.6 vs 57.5 % measured), which is why ``model_servo="auto"`` models it here."""
    from dataclasses import replace

    from plant import load_vessel
    from plant.scenarios import scenario
    from rhc.studies.experiment import ExperimentConfig, Realisation

    vessel, rudder = load_vessel("container")
    cfg = ExperimentConfig(scenario=scenario("S1"), vessel=vessel, rudder=rudder, duration=300.0)
    assert cfg.identification == 1000.0 and cfg.warm_up == 320.0
    assert cfg.model_servo_time_constant == 1.0 and (cfg.u_max, cfg.rate) == (10 * DEG, 5 * DEG)
    out = {}
    for servo in (True, False):
        real = Realisation(replace(cfg, model_servo=servo), 0)
        real.evaluate("open")
        real.evaluate("rhc")
        m = real.measures("rhc")
        assert m.bound_violations == 0
        assert np.max(np.abs(real.results["rhc"].delta)) <= 10 * DEG + 1e-12
        out[servo] = m.roll_rms_reduction_pct
    assert out[True] > 50.0 and out[True] > out[False] + 1.0


def test_vessel_checks_name_the_failing_quantity():
    from dataclasses import replace

    from plant import check_vessel

    ship = ContainerShip()
    out = check_vessel(ship, ContainerRudder(), 7.0)
    assert out["roll_period"] == pytest.approx(29.0, abs=0.5) and out["first_heel_deg_per_deg"] > 0
    assert out["steady_heel_deg_per_deg"] < 0 and 0.8 < out["slope_ratio"] < 0.9
    # A GM of 0.003 m gives a 290 s roll period: outside what a displacement ship has.
    with pytest.raises(ValueError, match="natural roll period"):
        check_vessel(replace(ship, GM=0.003), ContainerRudder(), 7.0)


def test_the_load_input_columns_are_the_inverse_mass_matrix_of_mss(linear):
    """How [Y, K, N] enter [v', p', r']: the inverse of MSS's mass matrix ``T M T^-1`` (Lcontainer.m) with the
    loads made nondimensional as ``Y / (rho/2 L^3)`` and ``K, N / (rho/2 L^5)`` (the prime system at 7 m/s:
    ``(U^2 / L) T tau'``, ``tau' = [Y / (rho/2 L^2 U^2), N / (rho/2 L^3 U^2), K / (rho/2 L^3 U^2)]``), within
    the 0.2 % that MSS's four-digit coefficients allow; phi and psi take no load."""
    _, A, B = linear
    E = lateral_model(ContainerShip(), ContainerRudder(), U)[2]
    T, Ti = np.diag([1, 1 / L, 1 / L]), np.diag([1, L, L])
    M = np.array([[0.01497, 0.0003525, -0.0002205], [0.0003525, 0.000875, 0], [-0.0002205, 0, 0.0000210]])
    q = 0.5 * 1025.0
    scale = np.diag([1 / (q * L**3), 1 / (q * L**5), 1 / (q * L**5)])  # over [Y, N, K]
    ref = (np.linalg.inv(T @ M @ Ti) @ scale)[np.ix_([0, 2, 1], [0, 2, 1])]  # [v, r, p] x [Y, N, K] reordered
    np.testing.assert_allclose(E[:3], ref, rtol=2e-3)
    assert not np.any(E[3:])


@pytest.mark.parametrize("heading_deg", [30.0, 60.0, 90.0, 135.0, 170.0])
def test_the_wave_roll_moment_off_beam_is_the_slope_averaged_along_the_hull(heading_deg):
    """``K_w = r rho g nabla GM`` times the wave slope ``k sin(chi) e^{-j k x cos(chi)}`` averaged over the
    length (trapezoids over 20001 stations, error below 1e-7), a quarter period ahead of the elevation; no
    sway force, no yaw moment. At 90 deg the average is the slope itself; the sinc's zeros (k L cos(chi) / 2 =
    pi) give none."""
    from plant.hulls.container import EFFECTIVE_SLOPE

    ship = ContainerShip()
    chi = math.radians(heading_deg)
    omega = np.array([0.2, 0.35, 0.5, 0.8, 1.1])
    gain = ship.wave_gain(ContainerRudder(), U, chi, omega)
    k = omega**2 / 9.81
    x = np.linspace(-L / 2, L / 2, 20001)
    slope = k[:, None] * math.sin(chi) * np.exp(-1j * np.outer(k, x) * math.cos(chi))
    mean = np.trapezoid(slope, x, axis=1) / L
    want = 1j * EFFECTIVE_SLOPE * ship.restoring * mean
    np.testing.assert_allclose(gain[1], want, rtol=1e-6, atol=1e-6 * np.abs(want).max())
    assert not np.any(gain[0]) and not np.any(gain[2])
