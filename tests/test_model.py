"""The augmented models (rhc.model): the slides' shaping-filter model and the load model, their stability
checks, initial states and the load columns that drive the hull."""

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
