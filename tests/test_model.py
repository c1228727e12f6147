"""The augmented models (rhc.model): the slides' shaping-filter model and the load model, their stability
checks, initial states, the load columns that drive the hull and the roll spectrum the models generate."""

import numpy as np
import pytest


def test_a_disturbance_filter_on_the_unit_circle_is_refused_and_one_inside_it_taken():
    """``spectral radius >= 1`` is unstable: an integrator (an eigenvalue of exactly 1) is refused, the same
    filter scaled by 0.999 is taken."""
    from rhc import AugmentedModel

    rot = np.array([[1.0, 0.25], [0.0, 0.5]])
    Ac, Bc = -np.eye(5) * 0.1, np.ones((5, 1))
    with pytest.raises(ValueError, match=r"Aw is unstable \(spectral radius 1.0000 >= 1\)"):
        AugmentedModel.build(Ac, Bc, rot)
    AugmentedModel.build(Ac, Bc, 0.999 * rot)


def test_the_load_model_s_initial_state_puts_each_measurement_in_its_own_state():
    """Load model: ``y = [p, r, phi, psi]`` go to the hull's p, r, phi, psi (the roll is the hull's); slides:
    the roll to the shaping filter's phi_w, p_w and the heading to the ship; nothing else is set."""
    from conftest import AR_BEAM, AW_BEAM

    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from rhc import AugmentedModel

    y = np.array([0.1, 0.2, 0.3, 0.4])
    load = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))
    x = load.initial_state(y)
    want = {"p": 0.1, "r": 0.2, "phi": 0.3, "psi": 0.4}
    assert {k: x[load.index(k)] for k in want} == want and np.count_nonzero(x) == 4
    slides = AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    x = slides.initial_state(y)
    want = {"p_w": 0.1, "phi_w": 0.3, "psi": 0.4}
    assert {k: x[slides.index(k)] for k in want} == want and np.count_nonzero(x) == 3


def test_each_models_outputs_are_the_measured_motions_of_its_named_states():
    """``y = C x = [p, r, phi, psi]``: slides eq. (7)-(9), the measured roll angle and rate are the ship's plus
    the waves' (``p_c + p_w``, ``phi_c + phi_w``); the load model's are the hull's own; each model's initial state
    from a measurement gives that measurement back (the slides' without its yaw rate, which it leaves at 0)."""
    from conftest import AR_BEAM, AW_BEAM

    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from rhc import AugmentedModel

    x = np.random.default_rng(3).normal(size=7)
    slides = AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    s = {name: x[slides.index(name)] for name in slides.states}
    np.testing.assert_allclose(slides.C @ x, [s["p_c"] + s["p_w"], s["r"], s["phi_c"] + s["phi_w"], s["psi"]],
                               rtol=1e-15)
    load = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))
    z = np.random.default_rng(4).normal(size=load.n)
    np.testing.assert_allclose(load.C @ z, [z[load.index(k)] for k in ("p", "r", "phi", "psi")], rtol=1e-15)
    y = np.array([0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(load.C @ load.initial_state(y), y, rtol=1e-15)
    np.testing.assert_allclose(slides.C @ slides.initial_state(y), [0.1, 0.0, 0.3, 0.4], rtol=1e-15)


def test_the_load_states_drive_the_hull_through_the_held_roll_and_yaw_moments():
    """The first load state enters the hull through the held roll moment's ZOH column, and with orders
    ``(q, q')`` the first yaw-load state through the yaw moment's; no other load state drives the hull. The
    columns by hand: ``int_0^Ts e^{A t} dt E`` from the block exponential of the continuous hull's ``[A, E]``
    (the moments scaled by ``rho g disp GM``, as the loads are)."""
    from conftest import AR_BEAM
    from scipy.linalg import block_diag, expm

    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from plant.hulls.linearize import lateral_model
    from rhc import AugmentedModel

    vessel, rudder, speed = NavalVessel(), Rudder(), 7.717
    A, _, E = lateral_model(vessel, rudder, speed)
    n = A.shape[0]
    block = np.zeros((n + 2, n + 2))
    block[:n, :n], block[:n, n:] = A, E[:, 1:3] * vessel.restoring  # E's columns: roll moment, yaw moment
    held = expm(block * 0.25)[:n, n:]
    ar = ar_companion(AR_BEAM)
    q = ar.shape[0]
    roll = AugmentedModel.for_ship_load(vessel, rudder, speed, ar)
    np.testing.assert_allclose(roll.A[:n, n], held[:, 0], rtol=1e-9, atol=1e-15)
    assert not roll.A[:n, n + 1:].any()
    both = AugmentedModel.for_ship_load(vessel, rudder, speed, block_diag(ar, ar), orders=(q, q))
    np.testing.assert_allclose(both.A[:n, n], held[:, 0], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(both.A[:n, n + q], held[:, 1], rtol=1e-9, atol=1e-15)
    drives = [j for j in range(n, both.n) if both.A[:n, j].any()]
    assert drives == [n, n + q]


def test_the_models_roll_spectrum_integrates_to_the_lyapunov_variance():
    """For the slides model the wave states are an output disturbance (block-diagonal A): the roll spectrum
    ``roll_spectrum`` generates is the wave filter's, and its integral over (0, pi / Ts) is the variance of
    phi_w from the discrete Lyapunov equation P = A_w P A_w' + Q_d (scipy), to 0.5 %."""
    from conftest import AW_BEAM
    from scipy import linalg

    from plant import NavalVessel, Rudder
    from rhc.model import AugmentedModel, roll_spectrum

    m = AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    Qd = np.diag([1e-4, 2e-4])
    w = np.linspace(1e-4, np.pi / m.Ts, 40001)
    area = np.trapezoid(roll_spectrum(m, Qd, w), w)
    P = linalg.solve_discrete_lyapunov(np.asarray(AW_BEAM), Qd)
    sl = m.disturbance_slice
    i = m.index("phi_w") - sl.start
    assert area == pytest.approx(P[i, i], rel=5e-3)


def _load_model(order: int = 2):
    from plant import NavalVessel, Rudder
    from rhc.model import AugmentedModel, ship_load_model

    Ac, Bc, Ec = ship_load_model(NavalVessel(), Rudder(), 7.717)
    Ad = np.zeros((order, order))
    Ad[0, :2] = [1.6, -0.8]  # a resonant AR(2) load, poles at radius 0.894
    Ad[1:, :-1] += np.eye(order - 1)
    return AugmentedModel.build_load(Ac, Bc, Ec, Ad, 0.25)


def test_the_roll_spectrum_integrates_to_the_stationary_roll_variance():
    """Parseval: the one-sided PSD of ``roll_spectrum`` over (0, pi / Ts) integrates to ``c P c'``, ``P`` the
    stationary covariance of the model driven by the disturbance noise (scipy's discrete Lyapunov solution,
    taken without the heading, which nothing else depends on and which only integrates)."""
    from scipy.linalg import solve_discrete_lyapunov

    from rhc.model import roll_spectrum

    m = _load_model()
    Qd = np.array([[1e-6, 0.0], [0.0, 0.0]])
    keep = [i for i in range(m.n) if i != m.index("psi")]
    Ed = np.zeros((m.n, 2))
    Ed[m.disturbance_slice] = np.eye(2)
    A, E = m.A[np.ix_(keep, keep)], Ed[keep]
    P = solve_discrete_lyapunov(A, E @ Qd @ E.T)
    c = m.C[2, keep]
    w = np.linspace(1e-6, np.pi / m.Ts, 40001)
    S = roll_spectrum(m, Qd, w)
    assert np.trapezoid(S, w) == pytest.approx(float(c @ P @ c), rel=1e-4)
    # Point by point (the integral alone cannot tell S(w) from its mirror S(pi / Ts - w)): scipy's frequency
    # response of the single-input system from the first disturbance state to the roll.
    import warnings

    from scipy.signal import BadCoefficients, dfreqresp, dlti

    few = np.array([0.3, 1.1, 2.0, 5.0])
    with warnings.catch_warnings():  # its transfer-function form has numerator terms of order 1e-17
        warnings.simplefilter("ignore", BadCoefficients)
        _, h = dfreqresp(dlti(A, E[:, :1], c[None, :], np.zeros((1, 1)), dt=m.Ts), few * m.Ts)
    np.testing.assert_allclose(roll_spectrum(m, Qd, few), m.Ts / np.pi * 1e-6 * np.abs(h) ** 2, rtol=1e-9)


def test_the_roll_spectrum_refuses_a_noise_covariance_of_the_wrong_size_by_its_size():
    from rhc.model import roll_spectrum

    with pytest.raises(ValueError, match="Qd must be the 3x3 disturbance noise covariance"):
        roll_spectrum(_load_model(3), np.eye(2), [0.5])


def test_the_models_refuse_an_unknown_disturbance_and_a_period_that_is_not_positive():
    from rhc.model import check_disturbance, discretize

    with pytest.raises(ValueError, match=r"disturbance must be one of"):
        check_disturbance("wind")
    with pytest.raises(ValueError, match=r"Ts must be positive, got 0.0"):
        discretize(np.eye(2), np.ones(2), 0.0)


def test_the_models_roll_period_and_hull_size_are_the_hulls():
    """``roll_period`` is 2 pi / w_n of ``roll_mode`` (the ZOH hull block's eigenvalues are exp(s Ts)), with and
    without the servo state; the hull block has 5 states, 6 with the servo."""
    import math

    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from plant.hulls.linearize import roll_mode
    from rhc.model import AugmentedModel

    want = 2 * math.pi / roll_mode(NavalVessel(), Rudder(), 7.717)[0]
    for servo, size in ((0.0, 5), (0.3, 6)):
        m = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion([0.9, -0.2]), servo=servo)
        assert m.hull_size == size
        assert m.roll_period == pytest.approx(want, rel=1e-6)


@pytest.mark.parametrize("roll, other", [(1.2, 0.3), (0.3, 1.2)])
def test_the_roll_period_is_the_mode_that_moves_the_roll_whichever_comes_first(roll, other):
    """A hull block (the ZOH of a continuous one, scipy's ``expm``) with two lightly damped pairs, one in
    sway-yaw and one in roll, the sway-yaw pair listed first by numpy's ``eig``: ``roll_period`` is the roll
    pair's ``2 pi / w_n`` to 1e-9, the faster or the slower of the two."""
    from scipy.linalg import expm

    from rhc.model import AugmentedModel

    def pair(w):
        return np.array([[0.0, 1.0], [-w * w, -0.1 * w]])

    Ac = np.zeros((5, 5))
    Ac[np.ix_([0, 2], [0, 2])] = pair(other)  # v, r
    Ac[np.ix_([3, 1], [3, 1])] = pair(roll)   # phi, p (phi' = p); psi left out, which puts the pair first
    lam, vec = np.linalg.eig(expm(0.25 * Ac))
    assert abs(vec[3, [k for k in range(5) if lam[k].imag > 0][0]]) < 1e-12  # eig lists the sway-yaw pair first
    m = AugmentedModel.build_load(expm(0.25 * Ac), np.ones((5, 1)), np.eye(5)[:, 1:2], np.array([[0.5]]), 0.25)
    assert m.roll_period == pytest.approx(2 * np.pi / roll, rel=1e-9)
