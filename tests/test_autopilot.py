"""The course autopilot (rhc.autopilot): its PD design on the Nomoto approximation against the closed loop's
heading poles on the full linearised hull."""

import numpy as np
import pytest

from plant import NavalVessel, Rudder
from rhc.autopilot import CourseAutopilot


@pytest.mark.parametrize("speed", [4.0, 7.717, 8.0])
def test_course_autopilot_places_the_heading_poles_on_the_full_linear_hull(speed):
    """The PD autopilot is designed on the Nomoto approximation (bandwidth 0.05 rad/s, damping 0.8); on the full
    5-state linearised hull (thesis eq. 2.9) the closed loop's slow heading pair lands there: within 15 % in
    frequency and 0.1 in damping, the roll pair staying damped."""
    from plant import linear_matrices

    ap = CourseAutopilot.design(NavalVessel(), Rudder(), speed)
    A, B = linear_matrices(NavalVessel(), Rudder(), speed)
    gain = np.zeros((1, 5))
    gain[0, 2], gain[0, 4] = ap.kd, ap.kp  # delta = kp psi + kd r over [v, p, r, phi, psi]
    ev = np.linalg.eigvals(A + B @ gain)
    assert np.all(ev.real < 0)
    slow = ev[np.argmin(np.abs(ev))]
    assert abs(slow) == pytest.approx(0.05, rel=0.15) and -slow.real / abs(slow) == pytest.approx(0.8, abs=0.1)


def test_a_lost_sensor_counts_as_no_error_not_as_heading_zero():
    """``kp (psi - psi_ref) + kd r``, worked by hand: a NaN heading leaves the yaw-rate term only (not a turn
    towards heading 0), a NaN yaw rate the heading term only."""
    ap = CourseAutopilot(kp=1.5, kd=2.0, psi_ref=0.3)
    assert ap.command([0.0, 0.1, 0.0, 0.5]) == pytest.approx(1.5 * 0.2 + 2.0 * 0.1, rel=1e-12)
    assert ap.command([0.0, 0.1, 0.0, float("nan")]) == pytest.approx(2.0 * 0.1, rel=1e-12)
    assert ap.command([0.0, float("nan"), 0.0, 0.5]) == pytest.approx(1.5 * 0.2, rel=1e-12)
    assert ap.step([0.0, 0.1, 0.0, float("nan")], u_prev=0.2) == pytest.approx(0.2, rel=1e-12)


def test_an_autopilot_without_an_optimiser_reports_no_solve():
    """``rhc.interface.Telemetry`` as documented for a controller without an optimiser: status ``"n/a"``, no
    iterations, no solve time, no fallback, no faults."""
    from rhc.interface import Telemetry

    ap = CourseAutopilot(kp=1.0, kd=2.0)
    ap.step([0.0, 0.1, 0.0, 0.2])
    assert ap.telemetry == Telemetry("n/a", 0, 0.0, False, 0, {})
    assert Telemetry().status == "n/a"
