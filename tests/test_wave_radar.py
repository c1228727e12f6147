"""The wave radar (plant.sensors.wave_radar): its reconstruction's quality, its band and prior, its scan window,
its predictable zone and the refusals of what is not a radar."""

import math

import numpy as np
import pytest
from conftest import forecast_correlation

from plant import NavalVessel, Rudder
from plant.sea.seaway import SeaState, WaveRealisation
from plant.sensors.wave_radar import RadarPreview


def test_radar_reconstruction_matches_design_anchors(sea_a):
    """The DSWP literature's best-linear-predictor check: about 0.98 roll-moment correlation with good coverage
    (ours: 0.95 over 0-15 s,
    its wave model being independent of the simulation's components); a 500 m blind zone with a 30 s window
    leaves the first seconds unforecast and the rest worse."""
    real, loads, vessel = sea_a
    r = RadarPreview(real, vessel, Rudder(), seed=3)
    leads = np.array([0.5, 5.0, 15.0])
    corr = forecast_correlation(r, loads, vessel.restoring, leads, np.arange(200.0, 320.0, 2.5))
    assert np.all(corr > 0.9)
    blind = RadarPreview(real, vessel, Rudder(), seed=3, range_min=500.0, window=30.0)
    assert blind.zone[0] > 0.5
    p = blind.preview(300.0)
    assert p is None or p.lead[0] > 0.0


def test_radar_coverage_says_why_a_quartering_sea_near_group_speed_has_no_forecast():
    """Sea of 9 s peak period from 30 deg off the stern at 15 kn: the ship moves at 7.72 cos 30 = 6.68 m/s along
    the wave direction, near the group speed g / (2 w) of the components that carry the roll load, so what the
    radar sees 100 m away (200 m at the 60 deg sector's edge) reaches it only after r / |c_g - U cos chi| - T_a;
    in head seas at the same speed the zone starts at lead 0."""

    vessel, speed = NavalVessel(), 15 * 0.514444
    r = RadarPreview(WaveRealisation.sample(SeaState(3.0, 9.0 / 1.2958, np.radians(30.0)), speed, 1,
                                            n_components=200), vessel, Rudder(), seed=1)
    text = r.coverage(2.5)
    m = int(np.argmax(np.abs(r.gain[1]) ** 2 * r.prior[::2]))
    cg = 9.81 / (2 * r.omega[m])
    v = speed * np.cos(np.radians(30.0))
    assert text.startswith("forecasts no lead from 0 to 2.5 s (only ")
    assert f"{cg:.3g} m/s" in text and f"{v:.3g} m/s" in text and "the ship overtakes them" in text
    assert f"the wave groups of period {2 * np.pi / r.omega[m]:.3g} s, which carry most of the roll load" in text
    assert f"{100.0 / abs(cg - v) - 60.0:.0f}-{1000.0 / abs(cg - v):.0f} s" in text
    head = RadarPreview(WaveRealisation.sample(SeaState(3.0, 9.0 / 1.2958, np.pi), speed, 1, n_components=200),
                        vessel, Rudder(), seed=1)
    assert head.coverage(2.5).startswith("forecasts leads 0-25 s")
    # Sailing at the group speed itself, what is seen never arrives.
    r.V = cg
    assert r.coverage(2.5).endswith(", so what the radar sees never reaches the ship")


def test_the_radar_loses_cells_with_a_probability_linear_in_range(sea_a):
    """The documented dropout: 0.1 at range_min, 0.5 at range_max and linear in range between, on every bearing
    upwave and downwave."""
    real, _, vessel = sea_a
    r = RadarPreview(real, vessel, Rudder(), seed=0)
    assert r.dropout == (0.1, 0.5)
    per_bearing = 0.1 + 0.4 * (r.ranges - r.range_min) / (r.range_max - r.range_min)
    np.testing.assert_allclose(r._p_lost, np.tile(per_bearing, 2 * r.bearings.size), rtol=0, atol=1e-15)


def test_the_radars_prior_holds_the_seas_variance_over_its_band(sea_a):
    """Each basis component's cosine and sine coefficients have the prior variance S(w) dw: summed (halved, two
    per component), the variance of the sea over the basis band, integrated here by quadrature (midpoint rule
    of 80 cells: within 1 %), and most of the sea's Hs^2 / 16."""
    from scipy.integrate import quad

    real, _, vessel = sea_a
    r = RadarPreview(real, vessel, Rudder(), seed=0)
    sea = real.sea
    dw = r.omega[1] - r.omega[0]
    lo, hi = r.omega[0] - dw / 2, r.omega[-1] + dw / 2
    band = quad(lambda w: float(sea.density(np.array([w]))[0]), lo, hi, limit=200)[0]
    assert 0.5 * r.prior.sum() == pytest.approx(band, rel=0.01)
    assert 0.9 * sea.hs**2 / 16 < band <= sea.hs**2 / 16 * 1.001


def test_the_radar_assimilates_the_scans_of_its_window_and_no_more(sea_a):
    """The reconstruction at scan n is the Gaussian posterior of the scans in [t_n - T_a, t_n]: with the
    documented T_a = 60 s and a scan every 2.5 s, the 24 scans n - 23 .. n (information summed, the prior's
    precision added) - worked here from the scans themselves."""
    from scipy import linalg

    real, _, vessel = sea_a
    r = RadarPreview(real, vessel, Rudder(), seed=0)
    assert (r.window, r.update_period) == (60.0, 2.5)
    n = 30
    scans = [r._scan(j) for j in range(n - 23, n + 1)]
    info = sum(s[0] for s in scans) + np.diag(1.0 / r.prior)
    mean, cov = r._posterior(n)
    np.testing.assert_allclose(mean, linalg.solve(info, sum(s[1] for s in scans), assume_a="pos"), rtol=1e-8,
                               atol=1e-12)
    np.testing.assert_allclose(cov, linalg.inv(info), rtol=1e-8, atol=1e-14)


@pytest.mark.parametrize("kw, match", [
    ({"dropout": (-0.1, 0.5)}, r"dropout must be two probabilities in \[0, 1\), got \(-0.1, 0.5\)"),
    ({"dropout": (0.1, 1.0)}, r"dropout must be two probabilities in \[0, 1\)"),
    ({"dropout": (0.1,)}, r"dropout must be two probabilities"),
    ({"range_min": 500.0, "range_max": 500.0}, r"range_max \(500.0 m\) must exceed range_min \(500.0 m\)"),
    ({"sector": math.pi / 2}, r"sector must be a half-angle in \[0, pi/2\) rad"),
    ({"sector": -0.1}, r"sector must be a half-angle"),
])
def test_the_radar_refuses_what_is_not_a_radar(sea_a, kw, match):
    """Dropout probabilities lie in [0, 1) (a certain loss is no radar), the range window is not empty, the
    scanned half-angle lies in [0, pi/2): each refused at construction, naming the argument."""
    real, _, vessel = sea_a
    with pytest.raises(ValueError, match=match):
        RadarPreview(real, vessel, Rudder(), seed=0, **kw)


def test_the_radar_forecasts_only_inside_its_zone_and_span(sea_a):
    """Every lead of a radar forecast, counted from its observation time, lies in the predictable zone and
    within the span, [zone start, min(zone end, span)], and reaches its end."""
    real, _, vessel = sea_a
    r = RadarPreview(real, vessel, Rudder(), seed=0)
    p = r.preview(90.0)
    from_obs = p.lead + p.age
    lo, hi = r.zone
    assert from_obs.min() >= lo - 1e-9 and from_obs.max() <= min(hi, r.span) + 1e-9
    # ... up to its end: the last lead on the 0.125 s grid at or before it.
    assert from_obs.max() == pytest.approx(np.floor(min(hi, r.span) / 0.125 + 1e-9) * 0.125)


@pytest.mark.parametrize("hs", [1.0, 2.5, 6.0])
def test_the_radars_band_is_where_the_spectrum_holds_two_percent_of_its_peak_whatever_the_height(hs):
    """The reconstruction's band ``_basis_band``: the ITTC spectrum ``172.75 Hs^2 / (T1^4 w^5) exp(-691 / (T1^4
    w^4))`` at 2 % of its peak, both edges found by scipy's brentq on that formula; the height scales the
    spectrum, not its shape, so the band is case A's at every Hs (to the 2000-point grid's step)."""
    from scipy.optimize import brentq

    from plant.sensors.wave_radar import BAND_FLOOR, _basis_band

    assert BAND_FLOOR == 0.02
    t1 = 7.5
    B = 691.0 / t1**4
    wp = (4 * B / 5) ** 0.25

    def shape(w):
        return w**-5 * np.exp(-B / w**4) / (wp**-5 * np.exp(-B / wp**4)) - 0.02

    lo, hi = brentq(shape, 0.2, wp), brentq(shape, wp, 10.0)
    sea = SeaState(hs, t1, math.pi / 2)
    got = _basis_band(sea)
    step = (sea.band()[1] - sea.band()[0]) / 1999
    assert got[0] == pytest.approx(lo, abs=step) and got[1] == pytest.approx(hi, abs=step)


@pytest.mark.parametrize("sector_deg, heading_deg", [(60.0, 30.0), (20.0, 180.0), (0.0, 90.0)])
def test_each_components_zone_is_the_nearest_along_wave_distance_over_its_relative_group_speed(sector_deg,
                                                                                               heading_deg):
    """A component of frequency ``w`` is known at the ship for leads from ``r_min cos(sector) / c - T_a`` to
    ``r_max / c``, ``c = |g / (2 w) - U cos(chi)|`` (the module docstring: the nearest cell along the wave
    direction is at the sector's edge), worked by hand for each basis component at three sectors and headings
    (none in beam seas, where ``c`` is the group speed itself)."""
    speed = 15 * 0.514444
    real = WaveRealisation.sample(SeaState(3.0, 9.0 / 1.2958, np.radians(heading_deg)), speed, 1, n_components=200)
    r = RadarPreview(real, NavalVessel(), Rudder(), seed=1, range_min=150.0, range_max=900.0, window=25.0,
                     sector=np.radians(sector_deg))
    c = np.abs(9.81 / (2 * r.omega) - speed * math.cos(np.radians(heading_deg)))
    np.testing.assert_allclose(r.zone_start, 150.0 * math.cos(np.radians(sector_deg)) / c - 25.0, rtol=1e-12)
    np.testing.assert_allclose(r.zone_end, 900.0 / c, rtol=1e-12)
