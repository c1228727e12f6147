"""The ship's linear response to the waves (plant.sea.wave_response): the roll variance against its calibration,
the time-domain roll disturbance (angle and rate) against the spectral integral and its own derivative, and the
encounter roll spectrum against scipy's quadrature."""

import math

import numpy as np
import pytest

from plant import NavalVessel, Rudder, scenario
from plant.sea.seaway import SeaState, WaveRealisation, encounter_frequency
from plant.sea.wave_response import encounter_roll_spectrum, roll_disturbance, roll_variance
from plant.units import DEG


def test_case_a_linear_open_loop_roll_rms_calibration():
    sc = scenario("A")
    rms = math.sqrt(roll_variance(NavalVessel(), Rudder(), 7.7, sc.sea)) / DEG
    assert rms == pytest.approx(9.3, rel=0.03)


def test_time_domain_roll_disturbance_matches_spectral_integral():
    sc = scenario("A")
    vessel, rudder = NavalVessel(), Rudder()
    target = roll_variance(vessel, rudder, sc.speed, sc.sea)
    t = np.arange(0.0, 1800.0, 0.25)
    ratios = []
    for seed in range(6):
        r = WaveRealisation.sample(sc.sea, sc.speed, seed)
        phi, p = roll_disturbance(r, t, vessel, rudder)
        ratios.append(np.var(phi) / target)
        # p_w is the time derivative of phi_w.
        np.testing.assert_allclose(np.gradient(phi, t)[10:-10], p[10:-10], atol=0.02 * np.abs(p).max())
    # Roll is narrow-band (zeta ~ 0.1): ~ 1800 s / (2 * 1/(zeta wn)) ~ 100 independent samples per record.
    assert abs(np.mean(ratios) - 1) < 0.15


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_the_encounter_roll_spectrum_holds_the_roll_variance_on_its_default_grid(name):
    """Every bin's mass is ``S(w) |RO(w)|^2 dw`` summed over the ``w`` that fall in it, so the density times the
    bins' widths sums to ``int S(w) |RO(w)|^2 dw`` (here by scipy's adaptive ``quad``, 1e-3), the waves met from
    behind (``we < 0``: in case B's quartering sea the ``w`` beyond ``g / (U cos chi)``, over 1 % of its roll
    variance) folded in at ``|we|``; the default grid is
    301 points from 0 to the larger of 3 rad/s and the band's highest encounter frequency (a calm sea's band is
    0.1-3 rad/s: beam on, its grid ends at 3 rad/s)."""
    from scipy.integrate import quad

    from plant import roll_response_operator

    sc = scenario(name)
    vessel, rudder = NavalVessel(), Rudder()
    grid, s = encounter_roll_spectrum(vessel, rudder, sc.speed, sc.sea)
    lo, hi = sc.sea.band(1e-7)
    top = max(3.0, float(np.abs(encounter_frequency(np.linspace(lo, hi, 20000), sc.speed, sc.sea.heading)).max()))
    assert len(grid) == 301 and grid[0] == 0.0 and grid[-1] == pytest.approx(top, rel=1e-12)
    edges = np.concatenate(([grid[0]], 0.5 * (grid[1:] + grid[:-1]), [grid[-1]]))

    def density(w):
        ro = roll_response_operator(vessel, rudder, sc.speed, sc.sea.heading, np.array([w]))
        return float(sc.sea.density(np.array([w]))[0] * ro[0] ** 2)

    # Split where the encounter frequency changes sign: quad's error estimate holds on either side.
    turn = 9.81 / (sc.speed * math.cos(sc.sea.heading)) if name == "B" else hi
    parts = [quad(density, a, b, limit=2000, epsabs=0.0, epsrel=1e-6, full_output=1)[:2]
             for a, b in ((lo, turn), (turn, hi)) if b > a]
    want = sum(v for v, _ in parts)
    assert all(err < 1e-5 * want for _, err in parts)
    assert float(np.sum(s * np.diff(edges))) == pytest.approx(want, rel=1e-3)
    if name == "B":
        assert parts[1][0] > 0.01 * want
    calm = SeaState(0.0, 7.5, math.pi / 2)
    grid, s = encounter_roll_spectrum(vessel, rudder, sc.speed, calm)
    assert len(grid) == 301 and grid[-1] == 3.0 and not np.any(s)
