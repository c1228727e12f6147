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
    length (trapezoids over 20001 stations, error below 1e-7), a quarter period ahead of the elevation, with
    the documented effective-slope factor ``r = 0.84`` (IMO weather criterion); no sway force, no yaw moment. At
    90 deg the average is the slope itself; the sinc's zeros (k L cos(chi) / 2 = pi) give none."""
    ship = ContainerShip()
    chi = math.radians(heading_deg)
    omega = np.array([0.2, 0.35, 0.5, 0.8, 1.1])
    gain = ship.wave_gain(ContainerRudder(), U, chi, omega)
    k = omega**2 / 9.81
    x = np.linspace(-L / 2, L / 2, 20001)
    slope = k[:, None] * math.sin(chi) * np.exp(-1j * np.outer(k, x) * math.cos(chi))
    mean = np.trapezoid(slope, x, axis=1) / L
    want = 1j * 0.84 * ship.restoring * mean
    np.testing.assert_allclose(gain[1], want, rtol=1e-6, atol=1e-6 * np.abs(want).max())
    assert not np.any(gain[0]) and not np.any(gain[2])


def _container_m(x, ui):
    """MSS ``container.m`` (tests/data/mss_container), transcribed statement by statement, for the comparison
    below: x = [u v r x y psi p phi delta n], ui = [delta_c (rad), n_c (rpm)]."""
    L = 175
    U = math.sqrt(x[0] ** 2 + x[1] ** 2)
    delta_max, Ddelta_max, n_max = 10, 5, 160
    delta_c = ui[0]
    n_c = ui[1] / 60 * L / U
    u, v = x[0] / U, x[1] / U
    p, r = x[6] * L / U, x[2] * L / U
    phi, psi = x[7], x[5]
    delta, n = x[8], x[9] / 60 * L / U
    m, mx, my = 0.00792, 0.000238, 0.007049
    Ix, alphay, lx = 0.0000176, 0.05, 0.0313
    ly, Iz = 0.0313, 0.000456
    Jx, Jz = 0.0000034, 0.000419
    g, nabla, AR, Delta, D, GM = 9.81, 21222, 33.0376, 1.8219, 6.533, 0.3 / L
    rho, t = 1025, 0.175
    W = rho * g * nabla / (rho * L**2 * U**2 / 2)
    Xuu, Xvr, Xrr, Xphiphi, Xvv = -0.0004226, -0.00311, 0.00020, -0.00020, -0.00386
    Kv, Kr, Kp, Kphi, Kvvv, Krrr = 0.0003026, -0.000063, -0.0000075, -0.000021, 0.002843, -0.0000462
    Kvvr, Kvrr, Kvvphi, Kvphiphi, Krrphi, Krphiphi = -0.000588, 0.0010565, -0.0012012, -0.0000793, -0.000243, 0.00003569
    Yv, Yr, Yp, Yphi, Yvvv, Yrrr = -0.0116, 0.00242, 0, -0.000063, -0.109, 0.00177
    Yvvr, Yvrr, Yvvphi, Yvphiphi, Yrrphi, Yrphiphi = 0.0214, -0.0405, 0.04605, 0.00304, 0.009325, -0.001368
    Nv, Nr, Np, Nphi, Nvvv, Nrrr = -0.0038545, -0.00222, 0.000213, -0.0001424, 0.001492, -0.00229
    Nvvr, Nvrr, Nvvphi, Nvphiphi, Nrrphi, Nrphiphi = -0.0424, 0.00156, -0.019058, -0.0053766, -0.0038592, 0.0024195
    kk, epsilon, xR, wp, tau, xp = 0.631, 0.921, -0.5, 0.184, 1.09, -0.526
    cpv, cpr, ga, cRr, cRrrr, cRrrv = 0.0, 0.0, 0.088, -0.156, -0.275, 1.96
    cRX, aH, zR, xH = 0.71, 0.237, 0.033, -0.48
    m11, m22, m32, m42, m33, m44 = m + mx, m + my, -my * ly, my * alphay, Ix + Jx, Iz + Jz
    if abs(delta_c) >= delta_max * math.pi / 180:
        delta_c = math.copysign(delta_max * math.pi / 180, delta_c)
    delta_dot = delta_c - delta
    if abs(delta_dot) >= Ddelta_max * math.pi / 180:
        delta_dot = math.copysign(Ddelta_max * math.pi / 180, delta_dot)
    n_c, n = n_c * U / L, n * U / L
    if abs(n_c) >= n_max / 60:
        n_c = math.copysign(n_max / 60, n_c)
    Tm = 5.65 / n if n > 0.3 else 18.83
    n_dot = 1 / Tm * (n_c - n) * 60
    vR = ga * v + cRr * r + cRrrr * r**3 + cRrrv * r**2 * v
    uP = u * ((1 - wp) + tau * ((v + xp * r) ** 2 + cpv * v + cpr * r))
    J = uP * U / (n * D)
    KT = 0.527 - 0.455 * J
    uR = uP * epsilon * math.sqrt(1 + 8 * kk * KT / (math.pi * J**2))
    alphaR = delta + math.atan(vR / uR)
    FN = -((6.13 * Delta) / (Delta + 2.25)) * (AR / L**2) * (uR**2 + vR**2) * math.sin(alphaR)
    T = 2 * rho * D**4 / (U**2 * L**2 * rho) * KT * n * abs(n)
    X = (Xuu * u**2 + (1 - t) * T + Xvr * v * r + Xvv * v**2 + Xrr * r**2 + Xphiphi * phi**2
         + cRX * FN * math.sin(delta) + (m + my) * v * r)
    Y = (Yv * v + Yr * r + Yp * p + Yphi * phi + Yvvv * v**3 + Yrrr * r**3 + Yvvr * v**2 * r + Yvrr * v * r**2
         + Yvvphi * v**2 * phi + Yvphiphi * v * phi**2 + Yrrphi * r**2 * phi + Yrphiphi * r * phi**2
         + (1 + aH) * FN * math.cos(delta) - (m + mx) * u * r)
    K = (Kv * v + Kr * r + Kp * p + Kphi * phi + Kvvv * v**3 + Krrr * r**3 + Kvvr * v**2 * r + Kvrr * v * r**2
         + Kvvphi * v**2 * phi + Kvphiphi * v * phi**2 + Krrphi * r**2 * phi + Krphiphi * r * phi**2
         - (1 + aH) * zR * FN * math.cos(delta) + mx * lx * u * r - W * GM * phi)
    N = (Nv * v + Nr * r + Np * p + Nphi * phi + Nvvv * v**3 + Nrrr * r**3 + Nvvr * v**2 * r + Nvrr * v * r**2
         + Nvvphi * v**2 * phi + Nvphiphi * v * phi**2 + Nrrphi * r**2 * phi + Nrphiphi * r * phi**2
         + (xR + aH * xH) * FN * math.cos(delta))
    detM = m22 * m33 * m44 - m32**2 * m44 - m42**2 * m33
    return np.array([
        X * (U**2 / L) / m11,
        -((-m33 * m44 * Y + m32 * m44 * K + m42 * m33 * N) / detM) * (U**2 / L),
        ((-m42 * m33 * Y + m32 * m42 * K + N * m22 * m33 - N * m32**2) / detM) * (U**2 / L**2),
        (math.cos(psi) * u - math.sin(psi) * math.cos(phi) * v) * U,
        (math.sin(psi) * u + math.cos(psi) * math.cos(phi) * v) * U,
        math.cos(phi) * r * (U / L),
        ((-m32 * m44 * Y + K * m22 * m44 - K * m42**2 + m32 * m42 * N) / detM) * (U**2 / L**2),
        p * (U / L),
        delta_dot,
        n_dot])


@pytest.mark.parametrize("x, ui", [
    # straight ahead at 7 m/s, 67 rpm; turning and heeled with the rudder over; a slow shaft (n <= 0.3, the
    # other time constant) with a command past the rudder's and shaft's limits; drifting with a yaw rate
    ([7.0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0, 67.0], [0.0, 67.0]),
    ([6.5, 0.4, 0.01, 10, 20, 0.3, 0.02, 0.05, 0.1, 80.0], [0.05, 90.0]),
    ([4.0, -0.3, -0.02, 0, 0, -1.0, -0.01, -0.08, -0.15, 15.0], [0.5, 200.0]),
    ([8.0, 0.8, 0.03, 0, 0, 2.0, 0.05, 0.1, 0.17, 120.0], [-0.5, -10.0]),
])
def test_the_hulls_derivatives_are_mss_container_m(x, ui):
    """``ContainerShip.derivatives`` against ``container.m`` transcribed above, to rounding: every state's
    derivative, the rudder and shaft machinery included."""
    np.testing.assert_allclose(ContainerShip().derivatives(x, ui), _container_m(x, ui), rtol=1e-10, atol=1e-14)


def test_the_particulars_are_container_ms():
    """Main dimensions and limits as ``container.m`` states them: L 175 m, B 25.40 m, draught d 8.50 m,
    nabla 21222 m^3, GM 0.3 m, propeller D 6.533 m, rudder area 33.0376 m^2, 10 deg, 5 deg/s, 160 rpm."""
    s = ContainerShip()
    assert (s.L, s.B, s.draught, s.nabla, s.GM, s.D, s.rho, s.g) == (175.0, 25.40, 8.50, 21222.0, 0.3, 6.533,
                                                                        1025.0, 9.81)
    assert (s.delta_max, s.rate_max, s.n_max) == (10.0 * DEG, 5.0 * DEG, 160.0)
    assert ContainerRudder().area == 33.0376
    assert (s.length, s.beam) == (175.0, 25.40) and s.draught == 8.50
