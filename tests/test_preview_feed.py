"""The preview loop of a study run (rhc.studies.preview_feed): the sensor each preview setting builds, what the
feed records and hands the controller at each sample, and the correlation a record states, checked against the
truth computed directly."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from plant.scenarios import scenario
from plant.sea.seaway import WaveRealisation
from plant.sea.wave_loads import WaveLoads
from plant.sensors.preview_sensors import ExactPreview, PreviewFaults, SurrogatePreview
from plant.sensors.wave_radar import RadarPreview
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.preview_feed import CORRELATION_LEADS, PreviewFeed, make_preview_sensor, radar_coverage


class _Recorder:
    """A controller that records what the feed hands it."""

    def __init__(self):
        self.calls = []

    def step(self, y, u_prev=None, psi_ref=None, preview=None):
        self.calls.append((y, u_prev, psi_ref, preview))
        return 0.0


def test_the_preview_correlation_of_a_perfect_forecast_is_one_at_every_lead():
    """``PreviewFeed.correlation``: a sensor whose forecast at each lead is the true roll moment at ``t +
    lead`` (over the restoring moment) correlates 1 with the truth at every lead; one 0.25 s late has, at each
    lead, the correlation of the truth at t + lead + 0.25 with the truth at t + lead over the same 200 samples
    (numpy's corrcoef of the two, computed here)."""
    class Loads:
        def forces(self, t):
            t = np.asarray(t, dtype=float)
            return 0 * t, 3.0 * np.sin(0.7 * t) + np.sin(1.9 * t + 0.3), 0 * t

    loads, lead = Loads(), np.linspace(0.0, 12.0, 49)
    for late, perfect in ((0.0, True), (0.25, False)):
        sensor = SimpleNamespace(preview=lambda t, late=late: SimpleNamespace(
            lead=lead, roll=loads.forces(t + lead + late)[1] / 2.0))
        feed = PreviewFeed(_Recorder(), sensor, 100.0, 0.25)
        for _ in range(200):
            feed.step(None)
        corr = feed.correlation(loads, 2.0)
        assert set(corr) == set(CORRELATION_LEADS)
        if perfect:
            assert all(c == pytest.approx(1.0, abs=1e-12) for c in corr.values())
        else:
            t = 100.0 + 0.25 * np.arange(200)
            for at, c in corr.items():
                want = np.corrcoef(loads.forces(t + at + late)[1], loads.forces(t + at)[1])[0, 1]
                assert c == pytest.approx(want, abs=1e-12) and c < 0.99


def test_the_feed_hands_the_sensors_newest_forecast_and_keeps_it_at_the_correlation_leads():
    """At sample k the feed asks the sensor at t0 + k Ts and hands its preview, the measurement and the previous
    command to the controller's step (no heading reference); it keeps the forecast roll linearly interpolated
    at CORRELATION_LEADS (1, 2.5, 5, 10 s), NaN beyond the forecast's leads, for no forecast and for one whose
    roll does not pair with its leads."""
    assert CORRELATION_LEADS == (1.0, 2.5, 5.0, 10.0)
    lead = np.array([0.0, 2.0, 4.0, 6.0])
    asked = []

    def preview(t):
        asked.append(t)
        k = len(asked) - 1
        if k == 1:
            return None
        if k == 2:
            return SimpleNamespace(lead=lead, roll=np.zeros(3))
        return SimpleNamespace(lead=lead, roll=t + 10 * lead)

    ctrl = _Recorder()
    feed = PreviewFeed(ctrl, SimpleNamespace(preview=preview), 50.0, 0.25)
    for k in range(4):
        assert feed.step(np.full(4, k), 0.1 * k) == 0.0
    assert asked == feed.times == [50.0, 50.25, 50.5, 50.75]
    assert [c[1] for c in ctrl.calls] == [0.0, 0.1, 0.2, pytest.approx(0.3)]
    assert all(c[2] is None for c in ctrl.calls) and ctrl.calls[1][3] is None
    np.testing.assert_array_equal(ctrl.calls[3][0], np.full(4, 3.0))
    want = [50.75 + 10 * 1.0, 50.75 + 10 * 2.5, 50.75 + 10 * 5.0, np.nan]
    np.testing.assert_array_equal(feed.forecasts[3], want)
    assert np.isnan(feed.forecasts[1]).all() and np.isnan(feed.forecasts[2]).all()


def test_a_lead_with_fewer_than_ten_forecasts_has_no_correlation():
    """Nine samples with a forecast at every lead give no correlation (None); ten give one."""
    class Loads:
        def forces(self, t):
            t = np.asarray(t, dtype=float)
            return 0 * t, np.sin(t), 0 * t

    lead = np.linspace(0.0, 12.0, 49)
    for n, some in ((9, False), (10, True)):
        feed = PreviewFeed(_Recorder(), SimpleNamespace(
            preview=lambda t: SimpleNamespace(lead=lead, roll=np.sin(t + lead))), 0.0, 0.25)
        for _ in range(n):
            feed.step(None)
        corr = feed.correlation(Loads(), 1.0)
        assert all((c is not None) is some for c in corr.values())


@pytest.fixture(scope="module")
def loads():
    sc = scenario("A")
    config = ExperimentConfig()
    return WaveLoads.for_vessel(config.vessel, config.rudder, WaveRealisation.sample(sc.sea, sc.speed, 0, 40))


def test_each_preview_setting_builds_its_sensor_with_the_configs_values(loads):
    """"none" no sensor; "exact" the true loads over the hull's restoring moment, one forecast a period;
    "surrogate" at the configured correlation and window; "radar" with the configured range, noise and window;
    faults wrap the sensor with their intervals counted from the end of the identification."""
    base = replace(ExperimentConfig(), identification_time=120.0)
    assert make_preview_sensor(base, loads, 0) is None
    exact = make_preview_sensor(replace(base, preview="exact"), loads, 0)
    assert isinstance(exact, ExactPreview) and exact.update_period == base.Ts
    assert exact.restoring == base.vessel.restoring and exact.loads is loads
    surrogate = make_preview_sensor(replace(base, preview="surrogate", preview_correlation=0.8,
                                            preview_window=20.0), loads, 0)
    assert isinstance(surrogate, SurrogatePreview) and (surrogate.correlation, surrogate.window) == (0.8, 20.0)
    radar = make_preview_sensor(replace(base, preview="radar", preview_range=(100.0, 900.0), preview_noise=0.2,
                                        preview_window=25.0), loads, 0)
    assert isinstance(radar, RadarPreview)
    assert (radar.range_min, radar.range_max, radar.noise, radar.window) == (100.0, 900.0, 0.2, 25.0)
    faulty = make_preview_sensor(replace(base, preview="exact", preview_faults=(("lost", 10.0, 20.0),
                                                                                ("late", 30.0, 40.0))), loads, 0)
    assert isinstance(faulty, PreviewFaults) and isinstance(faulty.sensor, ExactPreview)
    assert faulty.faults == [("lost", 130.0, 140.0), ("late", 150.0, 160.0)]


def test_only_a_radar_has_a_coverage_to_state():
    """``radar_coverage`` is None for every other preview setting."""
    for kind in ("none", "exact", "surrogate"):
        assert radar_coverage(replace(ExperimentConfig(), preview=kind)) is None


@pytest.mark.parametrize("horizon", [10, 12])
def test_a_radars_coverage_is_stated_over_the_rhc_horizon_in_seconds(horizon):
    """``radar_coverage`` is ``RadarPreview.coverage`` over ``N Ts`` seconds (2.5 s and 3 s at 0.25 s) of the
    configured radar on a seed-0 realisation of 200 components (built here); in case B's quartering sea the
    radar forecasts no lead within the horizon, and the sentence says so up to that horizon."""
    config = replace(ExperimentConfig(), preview="radar", scenario=scenario("B"), horizon=horizon,
                     preview_range=(150.0, 900.0), preview_noise=0.1, preview_window=25.0)
    sc = config.scenario
    radar = RadarPreview(WaveRealisation.sample(sc.sea, sc.speed, 0, n_components=200), config.vessel,
                         config.rudder, 0, range_min=150.0, range_max=900.0, noise=0.1, window=25.0)
    text = radar_coverage(config)
    assert text == radar.coverage(horizon * 0.25)
    assert text.startswith(f"forecasts no lead from 0 to {horizon * 0.25:g} s")


def test_a_preview_setting_built_at_run_time_builds_its_sensor(loads):
    """The setting is compared by value: a "surrogate" built at run time (as ``sys.argv``'s strings are) is the
    surrogate sensor."""
    kind = "".join(["surro", "gate"])
    sensor = make_preview_sensor(replace(ExperimentConfig(), preview=kind), loads, 0)
    assert isinstance(sensor, SurrogatePreview)


def test_a_forecast_of_two_leads_is_interpolated_at_the_correlation_leads():
    """Two leads are the fewest a line through them needs: 0 and 10 s with roll 0 and 1 give the leads / 10."""
    sensor = SimpleNamespace(preview=lambda t: SimpleNamespace(lead=np.array([0.0, 10.0]), roll=np.array([0.0, 1.0])))
    feed = PreviewFeed(_Recorder(), sensor, 0.0, 0.25)
    feed.step(None)
    np.testing.assert_allclose(feed.forecasts[0], np.array(CORRELATION_LEADS) / 10.0, rtol=1e-15)
