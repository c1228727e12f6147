"""Settings that follow the hull (``rhc.settings``) and the hull template (``plant.hulls.LinearHull``), checked on
hulls no setting was chosen on, against analytic values."""

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from plant import check_vessel, lateral_model
from plant.hulls import LinearHull, TemplateRudder, clarke_derivatives
from plant.hulls.linearize import roll_mode
from plant.scenarios import scenario
from plant.units import DEG, KNOT
from rhc.settings import HEADING_HORIZON, HORIZON_PERIODS, IDENTIFICATION_PERIODS, HullSettings, hull_settings
from rhc.studies.experiment import ExperimentConfig, Realisation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.hulls import PATROL_BOAT  # noqa: E402
from benchmarks.hulls.opv70 import OPV70  # noqa: E402


def test_the_naval_vessel_keeps_the_slides_horizon_and_its_windows():
    """Documented values: N = 10 (the slides'), 30 with a heading limit, 200 s of identification, 60 s warm-up."""
    s = hull_settings(ExperimentConfig().vessel, None, 15 * KNOT)
    assert (s.horizon, s.heading_horizon, s.identification_time, s.warm_up) == (10, 30, 200.0, 60.0)
    assert (HORIZON_PERIODS, HEADING_HORIZON, IDENTIFICATION_PERIODS) == (0.45, 30, 36)


@pytest.mark.filterwarnings("ignore:LinearHull.speed_range tops out:UserWarning")  # the patrol boat's 0.65, on purpose
def test_a_roll_period_doubled_doubles_the_horizon_in_seconds_and_the_load_order():
    """GM / 4 doubles a LinearHull's roll period (T = 2 pi k' / sqrt(g GM)): the horizon's span in seconds and
    the AR order double too (to the sample the rounding allows; the 35 m patrol boat stays below the order's
    cap), and identification scales with it."""
    hull = PATROL_BOAT
    slow = replace(hull, GM=hull.GM / 4)
    U = 7.0
    a, b = hull_settings(hull, None, U), hull_settings(slow, None, U)
    assert b.roll_period == pytest.approx(2 * a.roll_period, rel=0.01)
    assert abs(b.horizon * b.Ts - 2 * a.horizon * a.Ts) <= a.Ts
    assert abs(b.load_order - 2 * a.load_order) <= 1
    assert b.identification_time == pytest.approx(2 * a.identification_time, abs=100.0)
    # The rules, worked by hand from the roll period: N = round(0.45 T / Ts), q = ceil(1.5 T / Ts).
    for s in (a, b):
        assert s.horizon == round(0.45 * s.roll_period / 0.25)
        assert s.load_order == min(80, math.ceil(1.5 * s.roll_period / 0.25))


def test_settings_follow_the_control_period_and_refuse_nonsense():
    s = HullSettings.from_roll_period(10.0, 0.5)
    assert (s.horizon, s.load_order) == (9, 30)
    with pytest.raises(ValueError, match="roll_period"):
        HullSettings.from_roll_period(-1.0)
    with pytest.raises(ValueError, match="Ts"):
        HullSettings.from_roll_period(10.0, 0.0)


def test_config_reports_what_it_derived_and_what_was_given():
    cfg = ExperimentConfig(scenario=replace(scenario("A"), speed=15 * KNOT), vessel=OPV70())
    d = cfg.derived_settings()
    assert d["horizon"] == {"value": 17, "given": False, "rule": "0.45 roll periods"}
    assert d["load_order"]["value"] == 59 and not d["load_order"]["given"]
    given = replace(cfg, horizon=12, load_order=6, identification_time=150.0).derived_settings()
    assert [given[k]["given"] for k in ("horizon", "load_order", "identification_s")] == [True, True, True]
    assert (given["horizon"]["value"], given["load_order"]["value"]) == (12, 6)
    limited = replace(cfg, heading_limit=5 * DEG)
    assert limited.rhc_horizon == 30 and "30 samples" in limited.derived_settings()["horizon"]["rule"]
    # The weights in force (scaled to the hull unless given) and the servo state (OPV70: a 0.3 s servo, in the
    # model from half a period, 0.125 s, on).
    from dataclasses import asdict

    from rhc import RHCWeights
    from rhc.studies.experiment import hull_weights

    assert d["weights"] == {"value": asdict(hull_weights(cfg.vessel, cfg.rudder, cfg.scenario.speed)),
                            "given": False, "rule": d["weights"]["rule"]}
    assert d["weights"]["value"] != asdict(RHCWeights())
    own = replace(cfg, weights=RHCWeights(R=0.05), model_servo=False).derived_settings()
    assert own["weights"]["value"]["R"] == 0.05 and own["weights"]["given"]
    assert d["servo_in_model"]["value"] == (cfg.servo_time_constant >= 0.125) and not d["servo_in_model"]["given"]
    assert own["servo_in_model"] == {"value": False, "given": True, "rule": own["servo_in_model"]["rule"]}


def test_template_roll_mode_and_long_wave_roll_are_the_analytic_ones():
    """The template's roll period is 2 pi sqrt((1 + a44) m k^2 / (rho g nabla GM)); in beam waves a quarter of
    the roll frequency its roll over the wave slope is r_e / (1 - 1/16) (a quasi-static follower, damping
    negligible there); its linearisation equals its own matrices."""
    hull = LinearHull()
    k = 0.40 * hull.beam
    T = 2 * math.pi * math.sqrt(1.2 * hull.mass * k * k / hull.restoring)
    wn, zeta = roll_mode(hull, hull.rudder, 7.0)
    assert 2 * math.pi / wn == pytest.approx(T, rel=2e-3)
    assert zeta == pytest.approx(hull.roll_damping, rel=0.02)
    out = check_vessel(hull, None, 7.0)
    assert out["slope_ratio"] == pytest.approx(0.8 / (1 - 1 / 16), rel=5e-3)
    for U in (3.0, 7.0, 11.0):
        A, B, E = lateral_model(hull, hull.rudder, U)
        A0, B0, E0 = hull.matrices(hull.rudder, U)
        np.testing.assert_allclose(A, A0, rtol=1e-6, atol=1e-10)
        np.testing.assert_allclose(B, B0, rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(E, E0, rtol=1e-6, atol=1e-16)


def test_template_sway_yaw_stability_is_clarkes_criterion():
    """Clarke's straight-line stability index C = Yv (Nr) - Nv (Yr - m') (prime system, x_G = 0) has the sign of
    the sway-yaw subsystem's stability: positive for the template, negative when Nr is made small enough."""
    hull = LinearHull()
    c = clarke_derivatives(hull.length, hull.beam, hull.draught, hull.block_coefficient)
    m = hull.mass / (0.5 * hull.rho * hull.length**3)
    for derivatives in ({}, {"Nr": 0.2 * c["Nr"]}):
        h = replace(hull, derivatives=derivatives)
        d = {**c, **derivatives}
        index = d["Yv"] * d["Nr"] - d["Nv"] * (d["Yr"] - m)
        A = h.matrices(h.rudder, 7.0)[0][np.ix_([0, 2], [0, 2])]
        stable = bool(np.all(np.linalg.eigvals(A).real < 0))
        assert stable == (index > 0)
    assert clarke_derivatives(100.0, 13.0, 4.0, 0.5)["Yv"] == pytest.approx(
        -math.pi * 0.04**2 * (1 + 0.4 * 0.5 * 13 / 4), rel=1e-12)


@pytest.mark.parametrize("vessel", [OPV70(), PATROL_BOAT], ids=["opv70", "patrol35"])
def test_no_hull_s_defaults_roll_it_more_than_the_open_loop(vessel):
    """A short closed loop (120 s, seed 7) with the defaults on hulls no setting was chosen on: the RHC rolls
    the ship less than the course autopilot alone, within its bounds."""
    cfg = ExperimentConfig(scenario=replace(scenario("A"), speed=15 * KNOT), vessel=vessel, duration=120.0)
    real = Realisation(cfg, 7)
    real.evaluate("open")
    real.evaluate("rhc")
    m = real.measures("rhc")
    assert m.roll_rms_reduction_pct > 20.0
    assert m.bound_violations == 0 and m.fallbacks == 0


def test_the_autopilot_holds_a_directionally_unstable_hull():
    """With Nr at a fifth of Clarke's the template's sway-yaw motion is unstable (a positive real pole); the PD
    autopilot designed on its signed Nomoto time constant makes the whole linear closed loop stable."""
    from plant.hulls.linearize import linear_matrices
    from rhc.autopilot import CourseAutopilot

    c = clarke_derivatives(90.0, 13.0, 4.2, 0.5)
    hull = LinearHull(derivatives={"Nr": 0.2 * c["Nr"]})
    A, B = linear_matrices(hull, hull.rudder, 7.0)
    assert np.max(np.linalg.eigvals(A[:4, :4]).real) > 0
    ap = CourseAutopilot.design(hull, hull.rudder, 7.0)
    K = np.zeros((1, 5))
    K[0, 2], K[0, 4] = ap.kd, ap.kp                      # delta = kp psi + kd r
    assert np.max(np.linalg.eigvals(A + B @ K).real) < 0


def test_a_diverging_run_is_refused_not_measured():
    """A hull with almost no GM under a rudder held hard over heels past 60 deg: the run raises, naming it."""
    hull = LinearHull(GM=0.002)

    from rhc.interface import Telemetry

    class HardOver:
        telemetry = Telemetry()

        def step(self, y, u_prev=None):
            return hull.max_angle

        def reset(self, x0=None):
            pass

    cfg = ExperimentConfig(scenario=replace(scenario("M"), speed=7.0), vessel=hull, duration=60.0,
                           identification_time=40.0)
    real = Realisation(cfg, 0)
    with pytest.raises(ValueError, match="diverged: roll reached"):
        real.run_controller(HardOver(), "hard-over", {"controller": "open"})


def test_settings_state_their_rule_and_use_the_control_period_given():
    s = hull_settings(ExperimentConfig().vessel, None, 15 * KNOT, Ts=0.5)
    period = 2 * math.pi / roll_mode(ExperimentConfig().vessel, ExperimentConfig().vessel.default_rudder(),
                                     15 * KNOT)[0]
    assert s == HullSettings.from_roll_period(period, 0.5) and s.Ts == 0.5
    assert (s.horizon, s.load_order) == (round(0.45 * period / 0.5), math.ceil(1.5 * period / 0.5))
    rules = HullSettings.from_roll_period(5.5, 0.25).explain()
    assert rules["load_order"] == "1.5 roll periods of 22.0 samples, within 2..80"
    assert rules["horizon"] == "0.45 roll periods"
    assert rules["identification_time"] == "36 roll periods, rounded to 100 s, at least 100 s"
    assert rules["warm_up"] == "11 roll periods, rounded to 10 s, at least 10 s"


def test_template_formulas_by_hand():
    """KG's wall-sided estimate T/2 + B^2/(12 C_B T) - GM, the roll moment r_e rho g nabla GM k sin(chi)
    sin(x)/x with x = k L cos(chi) / 2 (at headings of 60 and 20 deg, and in beam seas, x = 0), the lift slope
    1.8 pi L / (sqrt(L^2 + 4) + 1.8), at one point each."""
    hull = LinearHull(KG=None)
    assert hull.kg == pytest.approx(4.2 / 2 + 13.0**2 / (12 * 0.5 * 4.2) - 1.1, rel=1e-12)
    w = 0.6
    k = w * w / 9.81
    for deg in (60.0, 20.0):  # cos(chi) != sin(chi): a swapped axis shows
        chi = math.radians(deg)
        x = k * 90.0 * math.cos(chi) / 2
        K = 0.8 * hull.restoring * k * math.sin(chi) * math.sin(x) / x
        gain = hull.wave_gain(hull.rudder, 7.0, chi, np.array([w]))
        assert gain.shape == (3, 1) and gain[1, 0] == pytest.approx(1j * K, rel=1e-12)
        assert gain[0, 0] == 0 and gain[2, 0] == 0
    beam = hull.wave_gain(hull.rudder, 7.0, math.pi / 2, np.array([w]))  # x = 0: the whole length in phase
    assert beam[1, 0] == pytest.approx(1j * 0.8 * 1025 * 9.81 * 0.5 * 90.0 * 13.0 * 4.2 * 1.1 * k, rel=1e-12)
    assert hull.restoring == pytest.approx(1025 * 9.81 * 0.5 * 90.0 * 13.0 * 4.2 * 1.1, rel=1e-12)
    assert TemplateRudder(aspect_ratio=2.0).lift_slope == pytest.approx(1.8 * math.pi * 2 / (math.sqrt(8) + 1.8))
    for field in ("length", "roll_damping", "max_rate"):
        with pytest.raises(ValueError, match=field):
            LinearHull(**{field: 0.0})


def test_roll_only_keeps_the_auto_order_and_the_yaw_choice_follows_its_scores():
    """``roll_only()`` of an auto-order estimator refits with the auto order; yaw_load="auto" keeps the yaw load
    exactly when its score is within YAW_TOLERANCE of the roll-only one (case B, seed 0: it is)."""
    from rhc.studies.experiment import YAW_TOLERANCE

    real = Realisation(ExperimentConfig(scenario=scenario("B"), duration=30.0), 0)
    est = real.load_estimator()
    scores = real.load_model_scores
    assert (scores["roll+yaw"] <= YAW_TOLERANCE * scores["roll"]) == (est.n_loads == 2)
    assert est.n_loads == 2 and scores["roll+yaw"] < 0.6 * scores["roll"]
    only = est.roll_only()
    assert only.auto_order and only.n_loads == 1 and only.order == est.order == 33
    assert est.roll_only(4).order == 4


def test_rrs_records_the_horizon_and_load_order_given_or_derived_at_the_speed_sailed(tmp_path, capsys):
    import json

    from rhc.studies.cli import main

    quick = ["--controllers", "rhc", "--realisations", "1", "--duration", "10", "--identification", "60",
             "--scheduler", "none", "--out", str(tmp_path)]
    assert main(["run", "--horizon", "5", "--load-order", "3", "--json", str(tmp_path / "a.json"), *quick]) == 0
    derived = json.loads((tmp_path / "a.json").read_text())["config"]["derived"]
    assert derived["horizon"]["value"] == 5 and derived["horizon"]["given"]
    assert derived["load_order"] == {"value": 3, "given": True, "rule": derived["load_order"]["rule"]}
    assert main(["run", "--speed", "10", "--json", str(tmp_path / "b.json"), *quick]) == 0
    derived = json.loads((tmp_path / "b.json").read_text())["config"]["derived"]
    at_10 = hull_settings(ExperimentConfig().vessel, None, 10 * KNOT)
    assert derived["horizon"] == {"value": at_10.horizon, "given": False, "rule": "0.45 roll periods"}
    assert derived["roll_period_s"]["value"] == pytest.approx(at_10.roll_period, rel=1e-12)
    # 60 s of identification fit at most AR(23) (10 q + 10 samples).
    assert derived["load_order"]["value"] == min(at_10.load_order, 23) and not derived["load_order"]["given"]
    capsys.readouterr()
    for bad in ("0", "121", "two"):
        with pytest.raises(SystemExit) as exit_:
            main(["run", "--load-order", bad, *quick])
        assert exit_.value.code == 2 and "--load-order" in capsys.readouterr().err
    assert main(["run", "--load-order", "120", "--no-yaw-load", "--duration", "0.5", "--identification", "310",
                 "--realisations", "1", "--controllers", "rhc", "--scheduler", "none", "--out", str(tmp_path)]) == 0


def test_the_heading_horizon_is_the_longer_of_the_hull_s_horizon_and_30():
    """``max(N, 30)``: the naval vessel's N = 10 is raised to 30; the container ship's 28.96 s roll period gives
    N = round(0.45 * 28.96 / 0.25) = 52, which a heading limit keeps."""
    from plant.hulls.container import ContainerShip

    naval = hull_settings(ExperimentConfig().vessel, None, 15 * KNOT)
    ship = ContainerShip()
    slow = hull_settings(ship, ship.default_rudder(), 7.0)
    assert round(0.45 * slow.roll_period / 0.25) == 52
    assert (naval.horizon, naval.heading_horizon) == (10, 30)
    assert (slow.horizon, slow.heading_horizon) == (52, 52)


def test_the_rules_at_their_edges_by_hand():
    """``Ts`` defaults to 0.25 s; a 0.2 s roll period still gets a horizon of 1 (round(0.36) = 0, at least 1);
    a 2 s one 100 s of identification (36 x 2 = 72, rounded to 100, at least 100); 5 s gives a warm-up of 11 x 5
    = 55 s, to 10 s: round(5.5) = 6 -> 60 s; ``hull_settings`` without a speed is at the middle of the range."""
    assert HullSettings.from_roll_period(5.49).Ts == 0.25
    assert HullSettings.from_roll_period(5.49).horizon == 10
    assert HullSettings.from_roll_period(0.2).horizon == 1
    assert HullSettings.from_roll_period(2.0).identification_time == 100.0
    assert HullSettings.from_roll_period(5.0).warm_up == 60.0
    # Rounded to the nearest, not up: 36 x 29 = 1044 s -> 1000 s; 36 x 30 = 1080 s -> 1100 s.
    assert HullSettings.from_roll_period(29.0).identification_time == 1000.0
    assert HullSettings.from_roll_period(30.0).identification_time == 1100.0
    hull = PATROL_BOAT
    lo, hi = hull.speed_range
    assert hull_settings(hull, None) == hull_settings(hull, None, 0.5 * (lo + hi))


def test_a_scenario_given_by_its_name_is_refused_with_the_way_to_build_it():
    with pytest.raises(TypeError, match=r"must be a plant.scenarios.Scenario \(e.g. scenario\('A'\)\), got str"):
        ExperimentConfig(scenario="A")


def test_a_short_identification_says_what_it_lowered_and_from_what():
    """30 s of identification for the naval vessel, whose rules ask AR(33) and a 60 s warm-up: AR(11), the
    most that 120 samples fit (10 q + 10), and a 30 s warm-up, each rule saying it was lowered and from what."""
    from rhc.studies.experiment import ExperimentConfig

    d = ExperimentConfig(identification_time=30.0).derived_settings()
    assert d["load_order"]["value"] == 11 and d["load_order"]["rule"].endswith(
        "; lowered from AR(33) to what the 30 s record fits (10 q + 10 samples)")
    assert d["warm_up_s"]["value"] == 30.0 and d["warm_up_s"]["rule"].endswith(
        "; cut from 60 s to the 30 s identification")
    full = ExperimentConfig().derived_settings()
    assert "lowered" not in full["load_order"]["rule"] and "cut" not in full["warm_up_s"]["rule"]
