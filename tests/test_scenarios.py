"""The named scenarios and the thesis grid (plant.scenarios): the seas and speeds the slides [DeDona2004] and
the thesis [Macovez2008] give, and the thesis's disturbance filter (eq. 3.13) by its coefficients and gain."""

import math

import control
import numpy as np
import pytest

from plant.scenarios import SCENARIOS, default_scenario, disturbance_filter, scenario, thesis_grid
from plant.sea.seaway import SeaState, encounter_frequency


@pytest.mark.parametrize("name, hs, t1, heading_deg, speed, vessel", [
    ("A", 2.5, 7.5, 90, 15 * 1852 / 3600, "naval"), ("B", 2.5, 7.5, 45, 15 * 1852 / 3600, "naval"),
    ("C", 4.0, 9.5, 135, 15 * 1852 / 3600, "naval"), ("M", 1.5, 7.5, 90, 15 * 1852 / 3600, "naval"),
    ("S1", 6.0, 24.0 / 1.2958, 45, 7.0, "container"), ("S2", 7.0, 22.0 / 1.2958, 50, 9.0, "container")])
def test_the_named_scenarios_are_the_slides_and_the_container_ships_seas(name, hs, t1, heading_deg, speed, vessel):
    """Slides page 41: A beam, B quartering, C bow at 15 kn in ITTC seas, M case A at Hs 1.5 m; the container
    ship's JONSWAP swells S1 (Tp 24 s, gamma 5) and S2 (Tp 22 s, gamma 3.3), T1 from Tp by the ITTC ratio."""
    sc = scenario(name)
    assert (sc.name, sc.vessel) == (name, vessel)
    assert (sc.sea.hs, sc.sea.heading) == (hs, pytest.approx(math.radians(heading_deg), rel=1e-15))
    assert sc.sea.t1 == pytest.approx(t1, rel=1e-4) and sc.speed == pytest.approx(speed, rel=1e-12)
    want = {"S1": ("jonswap", 5.0, 24.0), "S2": ("jonswap", 3.3, 22.0)}.get(name)
    if want:
        assert (sc.sea.spectrum, sc.sea.gamma, sc.sea.tp) == want
    else:
        assert sc.sea.spectrum == "ittc"


def test_scenario_names_are_case_insensitive_and_the_disturbance_filter_is_eq_3_13():
    """``scenario("b")`` is case B; an unknown name is refused with the names there are; thesis eq. 3.13,
    ``H(s) = 2 lambda w0 sigma s / (s^2 + 2 lambda w0 s + w0^2)``, has its peak gain ``sigma`` at ``w0`` (its
    magnitude evaluated by python-control on a grid around it), and its coefficients are those."""
    assert scenario("b").name == "B" and scenario("a") == scenario("A")
    for bad in ("D", 3):
        with pytest.raises(ValueError, match=r"scenario must be one of \['A', 'B', 'C', 'M', 'S1', 'S2'\]"):
            scenario(bad)
    H = disturbance_filter(0.8, 0.25, 2.0)
    num, den = (np.ravel(c) for c in control.tfdata(H))
    np.testing.assert_allclose(den, [1.0, 2 * 0.25 * 0.8, 0.64], rtol=1e-15)
    np.testing.assert_allclose(num, [2 * 0.25 * 0.8 * 2.0, 0.0], rtol=1e-15)
    assert abs(complex(H(0.8j))) == pytest.approx(2.0, rel=1e-12)
    assert abs(complex(disturbance_filter(0.8, 0.25)(0.8j))) == pytest.approx(1.0, rel=1e-12)  # sigma 1 by default
    w = np.linspace(0.1, 3.0, 2901)
    mag = np.abs(H(1j * w))
    assert w[np.argmax(mag)] == pytest.approx(0.8, abs=1e-3) and mag.max() == pytest.approx(2.0, rel=1e-6)
    # A thesis case's own filter: eq. 3.13 at its encounter frequency and damping, with the sigma it is given.
    case = thesis_grid()[0]
    for sigma in (1.0, 2.0):
        num, den = (np.ravel(c) for c in control.tfdata(case.disturbance_filter(sigma)))
        np.testing.assert_allclose(num, [2 * case.damping * case.omega_e * sigma, 0.0], rtol=1e-15)
        np.testing.assert_allclose(den, [1.0, 2 * case.damping * case.omega_e, case.omega_e**2], rtol=1e-15)


def test_each_hull_has_its_first_scenario():
    """By name, whether the name is a literal or built at run time (as ``sys.argv``'s strings are)."""
    assert default_scenario("naval") == "A" and default_scenario("container") == "S1"
    assert default_scenario("my_ship") == "A"
    assert default_scenario("".join(["contain", "er"])) == "S1"
    assert set(SCENARIOS) == {"A", "B", "C", "M", "S1", "S2"}


def test_the_thesis_grid_is_its_twelve_cells_at_8_m_s_with_their_encounter_frequencies():
    """Periods 6, 8, 10 s by quartering, beam, bow and head seas at 8 m/s (tables 5.1-6.6); each cell's filter
    is eq. 3.13 at its encounter frequency (eq. 3.19) with lambda 0.25 and peak gain 1; thesis tables 5.1-5.3
    print four of those frequencies to three decimals."""
    grid = thesis_grid()
    assert [(c.period, c.heading_name) for c in grid] == [
        (p, h) for p in (6.0, 8.0, 10.0) for h in ("quartering", "beam", "bow", "head")]
    degrees = {"quartering": 45, "beam": 90, "bow": 135, "head": 180}
    printed = {(6.0, "quartering"): 0.415, (6.0, "bow"): 1.679, (8.0, "head"): 1.288, (10.0, "bow"): 0.856}
    for c in grid:
        assert c.heading == pytest.approx(math.radians(degrees[c.heading_name]), rel=1e-15)
        if (c.period, c.heading_name) in printed:
            assert c.omega_e == pytest.approx(printed[(c.period, c.heading_name)], abs=2e-3)
        w = 2 * math.pi / c.period
        assert c.omega_e == pytest.approx(float(encounter_frequency(w, 8.0, c.heading)), rel=1e-15)
        assert c.omega_e == pytest.approx(w - w * w * 8.0 * math.cos(c.heading) / 9.81, rel=1e-12)
        assert c.damping == 0.25
        assert abs(complex(c.disturbance_filter()(1j * c.omega_e))) == pytest.approx(1.0, rel=1e-12)
    assert isinstance(scenario("A").sea, SeaState)
