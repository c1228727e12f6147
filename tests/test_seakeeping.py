"""Seakeeping measures on signals with known answers."""

import math

import control
import numpy as np
import pytest
from scipy import linalg

from plant import seakeeping as sk
from plant import thesis_rudder_to_roll
from plant.scenarios import disturbance_filter
from rhc.comparators import cheap_control, minimum_variance, sensitivity


def test_rms_significant_amplitude_and_reductions_of_a_sinusoid():
    """A sinusoid's RMS is its amplitude over sqrt 2, offset or not: ``rms`` removes the record's mean (a heel
    is not roll motion)."""
    t = np.linspace(0, 100, 100001)
    x = 3.0 * np.sin(2 * np.pi * 0.2 * t)
    assert sk.rms(x) == pytest.approx(3.0 / math.sqrt(2), rel=1e-4)
    assert sk.rms(x + 0.5) == pytest.approx(3.0 / math.sqrt(2), rel=1e-4)
    assert sk.rms([1.0, 2.0, 3.0, 4.0]) == pytest.approx(math.sqrt(1.25), rel=1e-15)
    assert sk.significant_amplitude(x) == pytest.approx(2 * 3.0 / math.sqrt(2), rel=1e-4)
    assert sk.reduction(1.0, 4.0) == pytest.approx(75.0)
    with pytest.raises(ValueError, match="off"):
        sk.reduction(1.0, 0.0)


def test_rro_is_the_rayleigh_exceedance_ratio():
    var_on, var_off, phi_star = 0.01, 0.04, 0.15
    p_on = math.exp(-phi_star**2 / (2 * var_on))
    p_off = math.exp(-phi_star**2 / (2 * var_off))
    assert sk.rro(phi_star, var_on, var_off) == pytest.approx(100 * (1 - p_on / p_off), rel=1e-12)
    assert sk.rro(phi_star, var_off, var_off) == pytest.approx(0.0, abs=1e-12)


def test_tipping_ratio_static_heel_is_tan_phi():
    phi = np.array([0.05, -0.1, 0.2])
    state = np.zeros((3, 6))
    state[:, 4] = phi
    ratio = sk.tipping_ratio(state, np.zeros((3, 3)))
    np.testing.assert_allclose(ratio, np.tan(phi), rtol=1e-12)
    # A lateral acceleration of the deck point enters with the opposite sign to gravity.
    accel = np.array([[1.0, 0.0, 0.0]])
    r = sk.tipping_ratio(np.zeros((1, 6)), accel)
    assert r[0] == pytest.approx(-1.0 / 9.81)


def test_interruption_count_by_hand():
    """Graham's tipping criterion for the standard person (l/h = 1/4): pulses just either side of 0.25 count
    and do not; events within the 1 s dead time of one another are one interruption."""
    t = np.arange(0, 20, 0.1)
    ratio = np.zeros_like(t)
    ratio[(t > 1.0) & (t < 1.3)] = 0.3  # event 1 (starboard)
    ratio[(t > 1.6) & (t < 1.8)] = 0.3  # within 1 s dead time of event 1: same interruption
    ratio[(t > 5.0) & (t < 5.5)] = -0.4  # event 2 (port)
    ratio[(t > 9.0) & (t < 9.2)] = 0.252  # event 3
    ratio[(t > 10.5) & (t < 10.7)] = 0.3  # event 4: 1.5 s after event 3, beyond the dead time
    ratio[(t > 12.0) & (t < 12.3)] = 0.248  # below the threshold: none
    ratio[(t > 13.0) & (t < 13.3)] = -0.248  # below it on the other side: none
    ratio[(t > 15.0) & (t < 15.3)] = -0.3  # event 5
    assert sk.count_interruptions(ratio, t) == 5
    assert sk.count_interruptions(ratio, t, dead_time=0.0) == 6
    assert sk.mii_per_minute(ratio, t) == pytest.approx(60 * 5 / (t[-1] - t[0]))


def test_rice_formula_matches_count_for_gaussian_noise_of_known_spectrum():
    rng = np.random.default_rng(0)
    n = 2000
    w = np.linspace(0.5, 1.5, n)
    dw = w[1] - w[0]
    S = np.exp(-((w - 1.0) ** 2) / (2 * 0.15**2))
    S *= 1.0 / (np.sum(S) * dw)  # m0 = 1 (m/s^2)^2
    amp = np.sqrt(2 * S * dw)
    m0, m2 = np.sum(S * dw), np.sum(w**2 * S * dw)
    t = np.arange(0, 4 * 3600, 0.1)
    x = sk_sum(t, w + rng.uniform(0, dw, n), amp, rng.uniform(-np.pi, np.pi, n))
    level = 2.0
    expected = 60 / math.pi * math.sqrt(m2 / m0) * math.exp(-level**2 / (2 * m0))
    counted = sk.mii_per_minute(x, t, threshold=level, dead_time=0.0)
    # ~ 0.9 crossings/min over 240 min: ~ 220 events, Poisson sd ~ 7 %; narrow-band clustering widens it.
    assert counted == pytest.approx(expected, rel=0.2)
    assert sk.rice_mii_per_minute(x, t, level) == pytest.approx(expected, rel=0.05)


def sk_sum(t, w, amp, ph):
    from plant import harmonic_sum

    return harmonic_sum(t, w, amp * np.exp(1j * ph))


def test_bound_violations_are_exact():
    umax, du = 0.5, 0.125  # binary fractions, so the differences below are exact
    assert sk.bound_violations([0.125, 0.25, 0.375, 0.5, 0.375], umax, du) == 0
    assert sk.bound_violations([0.125, 0.25, 0.37500001], umax, du) == 1
    assert sk.bound_violations([0.125, 0.25, 0.375, 0.5, 0.5625], umax, du) == 1
    assert sk.bound_violations([0.125, 0.25, 0.125, 0.0, 0.1875], umax, du, u_prev=0.5) == 2
    assert sk.fraction_at_limit([0.5, -0.5, 0.1, 0.0], 0.5) == 0.5


def test_fit_shaping_filter_recovers_parameters():
    w = np.linspace(1e-3, 400, 400_000)  # wide enough that the 1/w^2 tail holds < 0.1 % of the variance
    w0, lam, sigma = 0.9, 0.18, 0.3
    S = (2 * lam * w0 * sigma * w) ** 2 / ((w0**2 - w**2) ** 2 + (2 * lam * w0 * w) ** 2) / math.pi
    fw0, flam, fsigma = sk.fit_shaping_filter(w, S)
    assert fw0 == pytest.approx(w0, rel=1e-4) and flam == pytest.approx(lam, rel=1e-3)
    assert fsigma == pytest.approx(sigma, rel=2e-3)


def h2_squared(tf):
    ss = control.ss(tf)
    P = linalg.solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
    return float((ss.C @ P @ ss.C.T)[0, 0])


def test_cheap_control_bound_against_h2_norms():
    G = thesis_rudder_to_roll()
    H = disturbance_filter(math.pi / 4, 0.25, 1.0)
    open_var = h2_squared(H)
    assert open_var == pytest.approx(0.25 * math.pi / 4, rel=1e-9)
    ratio = sk.cheap_control_variance_ratio(0.1808, math.pi / 4, 0.25)
    assert ratio == pytest.approx(minimum_variance(G, H) / open_var, rel=1e-9)
    # The realisable cheap controller (5.29) cannot beat the bound.
    S = sensitivity(cheap_control(G, math.pi / 4, 0.25, 2.5, 10, 70), G)
    assert ratio <= h2_squared(S * H) / open_var < 1.0
    # The optimal (improper) loop has S H = 2 q H(q) / (s + q), whose H2 norm is the bound: check it pointwise
    # with very fast poles and a negligible high-pass, away from their corner frequencies.
    q = 0.1808
    C = cheap_control(G, math.pi / 4, 0.25, 1e4, 1e5, 1e5)
    w = np.linspace(0.05, 20, 200)
    SH = H(1j * w) / (1 + C(1j * w) * G(1j * w))
    np.testing.assert_allclose(SH, 2 * q * complex(H(q)).real / (1j * w + q), rtol=5e-3)


def test_the_deck_point_s_acceleration_is_the_rigid_body_one():
    """At ``r = (x, 0, z)`` (z down) on a ship turning at ``w = (p, 0, r)``: ``a = a_O + w' x r + w x (w x r)``
    with the origin's ``a_O = (., v' + u r, v p)``, by numpy's cross products; the tipping ratio's numerator
    ``g sin phi - a_y - (h/3) p'`` and denominator ``g cos phi - a_z`` (Graham's, h = 0.91 m)."""
    rng = np.random.default_rng(11)
    state = rng.normal(scale=[1.0, 0.5, 0.2, 0.1, 0.2, 0.3], size=(20, 6))
    state[:, 0] += 8.0
    accel = rng.normal(scale=[0.5, 0.3, 0.1], size=(20, 3))
    point = (-12.0, -7.5)
    num, den = sk.lateral_force_estimator(state, accel, point)
    r_vec = np.array([point[0], 0.0, point[1]])
    for k in range(20):
        u, v, p, r, phi = state[k, :5]
        vd, pd, rd = accel[k]
        w, wd = np.array([p, 0.0, r]), np.array([pd, 0.0, rd])
        a = np.array([0.0, vd + u * r, v * p]) + np.cross(wd, r_vec) + np.cross(w, np.cross(w, r_vec))
        assert num[k] == pytest.approx(9.81 * np.sin(phi) - a[1] - 0.91 / 3 * pd, rel=1e-12, abs=1e-12)
        assert den[k] == pytest.approx(9.81 * np.cos(phi) - a[2], rel=1e-12)


def test_the_rice_rate_of_a_sinusoid_by_hand():
    """x = A sin(w t) over whole periods: m0 = A^2 / 2, m2 = A^2 w^2 / 2, so the Rice rate is
    60 / pi * w * exp(-level^2 / A^2) per minute; at level^2 / A^2 = 1.5 (not a whole number) to 1e-4."""
    A, w = 0.8, 1.3
    t = np.linspace(0.0, 40 * 2 * np.pi / w, 200001)
    level = A * np.sqrt(1.5)
    want = 60.0 / np.pi * w * np.exp(-1.5)
    assert sk.rice_mii_per_minute(A * np.sin(w * t), t, level) == pytest.approx(want, rel=1e-4)
    # A still deck (no variance) crosses no level.
    assert sk.rice_mii_per_minute(np.full(t.size, 0.3), t, level) == 0.0


def test_the_shaping_filter_fit_recovers_the_filter_that_made_the_spectrum():
    """A spectrum made by thesis eq. 3.13's filter itself (w0 0.87 rad/s, lambda 0.25) on a coarse grid that
    misses w0 (its peak sample is below the true peak): the fit returns w0 and lambda to 1e-4."""
    w0, lam, sigma = 0.87, 0.25, 0.3
    w = np.linspace(0.2, 2.0, 40)
    s = (2 * lam * w0 * sigma * w) ** 2 / ((w0 * w0 - w * w) ** 2 + (2 * lam * w0 * w) ** 2) / np.pi
    assert np.min(np.abs(w - w0)) > 0.01
    fw0, flam, _ = sk.fit_shaping_filter(w, s)
    assert fw0 == pytest.approx(w0, rel=1e-4) and flam == pytest.approx(lam, rel=1e-4)


def test_the_seakeeping_formulas_refuse_what_is_not_a_spectrum_or_a_design():
    with pytest.raises(ValueError, match=r"spectrum must have positive variance"):
        sk.fit_shaping_filter([0.5, 1.0], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"q, w0 and lam must be positive"):
        sk.cheap_control_variance_ratio(-0.5, 1.0, 0.2)
