"""The linearisation of a hull (plant.hulls.linearize): the state-space outputs, the roll mode, the rudder
authority, and the cache's copies handed to each caller (the Jacobian against central differences of the naval
vessel's equations: tests/test_vessel.py)."""

import math

import numpy as np
import pytest

from plant import NavalVessel, Rudder, linearize


def test_linearize_statespace_outputs():
    sys = linearize(NavalVessel(), Rudder(), 8.0)
    assert sys.nstates == 5 and sys.noutputs == 4 and sys.ninputs == 1
    assert sys.output_labels == ["p", "r", "phi", "psi"]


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


def test_a_linearisation_handed_out_is_the_callers_own_copy():
    """``lateral_model`` caches each hull's linearisation; what it returns is a copy, so a caller that scales or
    edits it (as a study of a modified hull might) leaves every later linearisation, and the roll mode read from
    it, as they were."""
    from plant.hulls.linearize import lateral_model, roll_mode

    vessel, rudder = NavalVessel(), Rudder()
    before = [m.copy() for m in lateral_model(vessel, rudder, 7.717)]
    mode = roll_mode(vessel, rudder, 7.717)
    for m in lateral_model(vessel, rudder, 7.717):
        m *= 2.0
    for m, want in zip(lateral_model(vessel, rudder, 7.717), before, strict=True):
        np.testing.assert_array_equal(m, want)
    assert roll_mode(vessel, rudder, 7.717) == mode
