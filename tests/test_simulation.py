"""Closed-loop simulator and the slides' procedure."""

import json

import numpy as np
import pytest

from plant import NavalVessel, PropellerThrust, Rudder, WaveLoads, WaveRealisation, roll_disturbance, scenario
from plant.hulls.naval import hull_rhs
from plant.simulation import ShipSimulator
from plant.units import DEG
from rhc.autopilot import CourseAutopilot
from rhc.studies.experiment import ExperimentConfig, run_realisation


def test_fast_rhs_equals_vessel_derivatives():
    vessel = NavalVessel()
    for rudder in (Rudder(), Rudder(stall="drop"), Rudder.table_2_1()):
        thrust = PropellerThrust.for_speed(vessel, 7.717)
        f = hull_rhs(vessel, rudder, thrust.thrust)
        rng = np.random.default_rng(0)
        for _ in range(50):
            x = np.array([7.7, 0.3, 0.1, 0.02, 0.2, 0.1]) * rng.normal(size=6)
            delta = rng.uniform(-0.6, 0.6)
            w = rng.normal(size=3) * np.array([1e5, 1e5, 1e6])
            tau = thrust.tau() + rudder.forces(delta, x[0]) + np.concatenate(([0.0], w))
            ref = vessel.derivatives(x, tau)
            got = f(x[0], x[1], x[2], x[3], x[4], delta, *w)
            np.testing.assert_allclose(got, ref[:4], rtol=1e-10, atol=1e-13)


def test_calm_water_equilibrium_is_kept():
    sim = ShipSimulator(speed=7.717)
    res, final, _ = sim.run(None, 50.0)
    np.testing.assert_allclose(res.state[:, 1:], 0.0, atol=1e-15)
    # Only the rudder's profile drag decelerates the ship.
    assert res.speed[-1] < 7.717 and res.speed[-1] > 7.70


def test_rk4_step_is_converged():
    sc = scenario("A")
    loads = WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, 4))
    ap = CourseAutopilot.design(NavalVessel(), Rudder(), sc.speed)
    coarse, _, _ = ShipSimulator(speed=sc.speed, loads=loads).run(ap, 100.0)
    fine, _, _ = ShipSimulator(speed=sc.speed, loads=loads, dt=ShipSimulator().dt / 2).run(ap, 100.0)
    err = np.abs(coarse.roll - fine.roll[::2]).max()
    assert err < 1e-3 * np.abs(fine.roll).max()
    assert coarse.roll.std() == pytest.approx(fine.roll.std(), rel=5e-4)


def test_a_rudder_step_sails_as_an_adaptive_integrator_with_the_machinerys_exact_angle():
    """A 0.3 rad command held from rest in calm water (the rudder ramps at its rate limit, then closes
    exponentially): the RK4 run equals scipy's DOP853 (rtol 1e-11) on the hull's own right-hand side driven by the
    machinery's closed-form angle at every instant, to 1e-4 of the roll's peak (the RK4 error at the default
    0.125 s step is about 1e-5)."""
    from scipy.integrate import solve_ivp

    from plant.rudder import RudderMachinery
    from rhc.studies.limits import Plan

    sim = ShipSimulator(speed=7.717)
    res, _, _ = sim.run(Plan([0.3]), 10.0)
    x0, f = sim.vessel.simulation_rhs(sim.rudder, sim.speed)

    def angle(t):
        return RudderMachinery(**sim.machinery_settings).advance(0.3, t)

    ref = solve_ivp(lambda t, x: f(list(x), angle(t), 0.0, 0.0, 0.0), (0.0, 10.0), x0, method="DOP853",
                    rtol=1e-11, atol=1e-13, t_eval=res.t, max_step=0.01)
    np.testing.assert_allclose(res.delta, [angle(t) for t in res.t], rtol=0, atol=1e-12)
    assert np.abs(res.roll - ref.y[4]).max() < 1e-4 * np.abs(ref.y[4]).max()
    assert np.all(np.abs(res.state - ref.y.T).max(axis=0) < 1e-4 * np.abs(ref.y.T).max(axis=0))


def test_motion_superposition_adds_the_linear_roll_disturbance():
    sc = scenario("A")
    r = WaveRealisation.sample(sc.sea, sc.speed, 9)
    sim = ShipSimulator(speed=sc.speed, loads=WaveLoads.from_realisation(r), wave_input="motion")
    res, _, _ = sim.run(None, 60.0, t0=30.0)
    phi_w, p_w = roll_disturbance(r, res.t)
    np.testing.assert_allclose(res.roll, phi_w, atol=1e-12)
    np.testing.assert_allclose(res.roll_rate, p_w, atol=1e-12)
    # What the noiseless sensors measure every 0.25 s is that superposed motion: [p, r, phi, psi].
    i = np.searchsorted(res.t, res.t_ctrl)
    np.testing.assert_allclose(res.y[:, 0], p_w[i], atol=1e-12)
    np.testing.assert_allclose(res.y[:, 2], phi_w[i], atol=1e-12)


def test_run_is_reproducible_and_rhc_respects_bounds():
    cfg = ExperimentConfig(identification_time=100.0, duration=60.0)
    a = run_realisation(cfg, 3, controllers=("open", "rhc", "notch"))
    b = run_realisation(cfg, 3, controllers=("open", "rhc", "notch"))
    for name in ("open", "rhc", "notch"):
        np.testing.assert_array_equal(a.results[name].roll, b.results[name].roll)
    m = a.measures["rhc"]
    assert m.bound_violations == 0
    assert m.max_abs_rudder <= 25 * DEG
    assert m.max_abs_rudder_rate <= 20 * DEG + 1e-9
    # The open-loop reference and every controller start from the same state at the same time.
    assert a.results["rhc"].t[0] == a.results["open"].t[0] == 100.0
    np.testing.assert_array_equal(a.results["rhc"].state[0], a.results["open"].state[0])


def test_result_serialisation_roundtrip(tmp_path):
    sim = ShipSimulator(speed=7.717)
    res, _, _ = sim.run(CourseAutopilot(kp=0.1, kd=1.0), 5.0)
    data = json.loads(res.to_json(tmp_path / "r.json"))
    np.testing.assert_allclose(data["phi"], res.roll)
    text = res.to_csv(tmp_path / "r.csv")
    assert text.splitlines()[0].startswith("t,u,v,p,r,phi,psi")
    assert len(text.splitlines()) == res.t.size + 1


def test_bad_arguments():
    with pytest.raises(ValueError, match="wave_input"):
        ShipSimulator(wave_input="both")
    with pytest.raises(ValueError, match="multiple"):
        ShipSimulator().run(None, 1.1)
    with pytest.raises(ValueError, match="duration"):
        ExperimentConfig(duration=4000.0)
    with pytest.raises(ValueError, match="unknown controllers"):
        run_realisation(ExperimentConfig(), 0, controllers=("lqr",))


def test_local_dask_cluster_gives_the_serial_numbers():
    from rhc.studies.runner import run_study

    base = ExperimentConfig(identification_time=50.0, duration=20.0)
    kw = dict(scenarios=("A", "C"), controllers=("open", "rhc"), horizons=(1, 5), realisations=2, seed=7, base=base)
    serial = run_study(scheduler="none", **kw)["runs"]
    parallel = run_study(scheduler="local", workers=2, **kw)["runs"]
    assert serial == parallel
    assert len(serial) == 2 * 2 * 3


def test_a_simulator_run_from_another_start_time_sails_that_times_waves():
    """The simulator keeps the wave series of its last window: a run of the same length from another ``t0``
    must sail that time's waves, as a fresh simulator does (the cache is keyed by start time and length)."""
    sc = scenario("A")
    real = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(2), 200)
    loads = WaveLoads.for_vessel(NavalVessel(), Rudder(), real)
    sim = ShipSimulator(NavalVessel(), Rudder(), sc.speed, loads)
    sim.run(None, 20.0, 0.0)
    again = sim.run(None, 20.0, 100.0)[0]
    fresh = ShipSimulator(NavalVessel(), Rudder(), sc.speed, loads).run(None, 20.0, 100.0)[0]
    np.testing.assert_array_equal(again.roll, fresh.roll)


def test_every_grid_point_records_the_hull_derivative_under_the_wave_loads_of_its_instant():
    """``accel[k]`` is the hull's right-hand side at ``(state_k, delta_k)`` under the loads at ``t_k``, read from
    ``WaveLoads.forces`` itself, at every grid point, the last one included."""
    sc = scenario("A")
    loads = WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, 4))
    sim = ShipSimulator(speed=sc.speed, loads=loads)
    res, _, _ = sim.run(CourseAutopilot.design(NavalVessel(), Rudder(), sc.speed), 5.0, t0=10.0)
    Y, K, N = loads.forces(res.t)
    ref = np.array([sim._f(list(res.state[k]), res.delta[k], Y[k], K[k], N[k])[1:4] for k in range(res.t.size)])
    np.testing.assert_allclose(res.accel, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_motion_superposition_keeps_the_roll_acceleration_the_derivative_of_the_roll_rate():
    """With ``wave_input="motion"`` the superposed roll rate's central difference is the recorded roll
    acceleration (the wave response's ``p_w'`` added to the roll row, not to the yaw's; ``roll_acceleration``
    is that row), to the difference's error ``(w dt)^2 / 6`` (below 1 % here), and the roll's is the roll rate;
    the yaw acceleration stays the hull's, zero in calm water."""
    sc = scenario("A")
    sim = ShipSimulator(speed=sc.speed, loads=WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, 9)),
                        wave_input="motion")
    res, _, _ = sim.run(None, 30.0, t0=30.0)
    dp = (res.roll_rate[2:] - res.roll_rate[:-2]) / (2 * sim.dt)
    scale = np.abs(res.accel[:, 1]).max()
    assert scale > 0.01
    np.testing.assert_allclose(res.accel[1:-1, 1], dp, atol=0.01 * scale)
    # The result's named motions are these columns: the roll acceleration the measures take (roll_acc_rms)
    # and the roll whose central difference is the roll rate.
    np.testing.assert_allclose(res.roll_acceleration[1:-1], dp, atol=0.01 * scale)
    dphi = (res.roll[2:] - res.roll[:-2]) / (2 * sim.dt)
    np.testing.assert_allclose(res.roll_rate[1:-1], dphi, atol=0.01 * np.abs(res.roll_rate).max())
    np.testing.assert_allclose(res.accel[:, 2], 0.0, atol=1e-12)


@pytest.mark.parametrize("dt, Ts, duration, steps, samples", [(0.25, 0.25, 0.75, 3, 3), (0.05, 0.1, 0.3, 6, 3)])
def test_a_run_of_any_whole_number_of_steps_has_one_grid_point_more(dt, Ts, duration, steps, samples):
    """Odd step counts (dt = Ts) and periods that are not binary fractions (0.1 s) included."""
    res, _, _ = ShipSimulator(speed=7.717, dt=dt).run(None, duration, Ts=Ts)
    assert res.t.size == res.state.shape[0] == res.accel.shape[0] == res.delta.size == steps + 1
    np.testing.assert_allclose(res.t, dt * np.arange(steps + 1), atol=1e-12)
    assert res.t_ctrl.size == res.command.size == samples


def test_a_run_refuses_a_duration_that_is_not_positive_and_a_result_starts_without_fallbacks():
    for duration in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="duration must be positive"):
            ShipSimulator().run(None, duration)
    from plant.simulation import SimulationResult

    empty = np.zeros(1)
    res = SimulationResult(empty, np.zeros((1, 6)), np.zeros((1, 3)), empty, empty, empty, np.zeros((1, 4)), empty, [])
    assert res.fallbacks == 0 and res.faults == {} and res.meta == {}


def test_an_unstable_load_estimate_is_scaled_to_spectral_radius_0995_in_the_model():
    """``augmented_model``: an AR block with a pole outside the unit circle (the identified coefficients
    a_j scaled by c^j, which scales every pole by c) enters the model with its poles scaled to spectral radius
    0.995, their directions kept; a stable block enters unchanged."""
    from dataclasses import replace

    from rhc.studies.experiment import Realisation, augmented_model

    real = Realisation(replace(ExperimentConfig(), duration=10.0, yaw_load=False), 0)
    est = real.load_estimator(order=4)  # a low order: a companion matrix's poles are well conditioned
    q = est.orders[0]
    stable = np.linalg.eigvals(est.A_d[:q, :q])
    assert np.max(np.abs(stable)) < 1
    model, _ = augmented_model(real.config, est)
    d = [i for i, s in enumerate(model.states) if s.startswith("d_")]
    np.testing.assert_array_equal(model.A[np.ix_(d, d)], est.A_d[:q, :q])
    c = 1.2 / np.max(np.abs(stable))
    est._theta = est.theta * c ** np.arange(1, q + 1)  # the companion's first row: its poles times c
    assert np.max(np.abs(np.linalg.eigvals(est.A_d))) == pytest.approx(1.2, rel=1e-9)
    model, _ = augmented_model(real.config, est)
    poles = np.linalg.eigvals(model.A[np.ix_(d, d)])
    assert np.max(np.abs(poles)) == pytest.approx(0.995, abs=1e-9)
    want = stable * 0.995 / np.max(np.abs(stable))
    assert all(np.min(np.abs(poles - w)) < 1e-7 for w in want)


def test_a_sea_change_time_counts_from_the_identifications_end_and_a_preview_range_is_near_then_far():
    """``change_time`` is the identification plus ``change_at`` (the run starts when the identification
    ends); ``preview_range`` must be two finite ranges with 0 <= nearest < farthest."""
    cfg = ExperimentConfig(change_to=scenario("B"), change_at=50.0)
    assert cfg.change_time == cfg.identification + 50.0 and ExperimentConfig().change_time is None
    assert ExperimentConfig(preview="radar", preview_range=(0.0, 50.0)).preview_range == (0.0, 50.0)
    for bad in ((100.0, 50.0), (-1.0, 50.0), (50.0, 50.0), (0.0, float("inf"))):
        with pytest.raises(ValueError, match=r"preview_range must be \(nearest, farthest\)"):
            ExperimentConfig(preview="radar", preview_range=bad)


def test_a_studys_realisation_i_sails_seed_plus_i_and_its_summary_is_the_plain_mean():
    """``run_study(seed=s)``: realisation ``i`` records ``realisation_seed = s + i`` and the open-loop roll of
    ``Realisation(config, s + i)``; every summarised field is the mean of the records' values."""
    from dataclasses import replace

    from rhc.studies.experiment import Realisation
    from rhc.studies.runner import RECORD_FIELDS, run_study

    base = replace(ExperimentConfig(), duration=10.0, identification_time=60.0)
    study = run_study(("A",), ("open",), realisations=2, seed=3, workers=1, base=base)
    runs = sorted(study["runs"], key=lambda r: r["realisation"])
    assert [r["realisation_seed"] for r in runs] == [3, 4]
    real = Realisation(replace(base, scenario=scenario("A")), 4)
    assert runs[1]["roll_rms_deg"] == pytest.approx(real.measures("open").roll_rms / DEG, rel=1e-12)
    entry = study["summary"][("A", "open", None, None)]
    for f in RECORD_FIELDS[4:]:
        vals = [r[f] for r in runs if r[f] is not None]
        if vals:
            assert entry[f] == pytest.approx(np.mean(vals), rel=1e-12), f


def test_the_experiments_documented_edges_and_names_made_at_run_time():
    """A rudder angle limit of 2 rad is refused as degrees; ``change_at`` must be a whole number of periods
    inside the window; the servo rule states its 0.125 s;
    a comparator plant and a controller named by strings made at run time (as a command line gives them, not
    interned literals) are the thesis plant and the autopilot; a re-identification at the very instant of the
    change counts as 0 s after it, and the earlier switches not at all."""
    from dataclasses import replace
    from types import SimpleNamespace

    from plant.hulls.linearize import thesis_rudder_to_roll
    from rhc.studies.experiment import Realisation, _change_measures, comparator_plant

    sea = scenario("B")
    with pytest.raises(ValueError, match=r"rudder_limits\[0\] = 2.0 rad is not below pi/2: give the angle in rad"):
        ExperimentConfig(rudder_limits=(2.0, 0.1))
    for at, ok in ((50.25, True), (0.25, True), (50.1, False), (0.1, False), (0.0, False), (-50.0, False),
                   (300.0, False)):
        if ok:
            assert ExperimentConfig(change_to=sea, change_at=at).change_at == at
        else:
            with pytest.raises(ValueError, match="change_at must be a whole multiple of Ts inside"):
                ExperimentConfig(change_to=sea, change_at=at)
    rule = ExperimentConfig().derived_settings()["servo_in_model"]["rule"]
    assert rule.endswith("is at least 0.125 s, half a period")
    thesis = "".join(["the", "sis"])
    got, want = comparator_plant(ExperimentConfig(comparator_plant=thesis)), thesis_rudder_to_roll()
    np.testing.assert_array_equal(np.ravel(got.num[0][0]), np.ravel(want.num[0][0]))
    real = Realisation(replace(ExperimentConfig(), duration=10.0, identification_time=60.0), 0)
    assert real.controller("".join(["op", "en"])) is real.autopilot
    cfg = ExperimentConfig(change_to=sea, change_at=50.0, duration=100.0)
    t = cfg.identification + np.arange(0.0, 100.0, 0.125)
    switches = [float(x) for x in np.array([30.0, 50.0, 70.0])]  # made at run time, as a simulation's are
    res = SimpleNamespace(t=t, roll=np.ones_like(t), meta={"switch_times": switches})
    out = _change_measures(res, SimpleNamespace(t=t, roll=2 * np.ones_like(t)), cfg)
    assert out["reidentifications"] == 3 and out["reidentification_time"] == 0.0


def test_an_unstable_shaping_filter_estimate_is_scaled_to_spectral_radius_0995_in_the_model():
    """The slides' model: an identified ``A_w`` with spectral radius 1.2 enters the augmented model as
    ``A_w * 0.995 / 1.2`` (slides eq. (15) needs a stable filter); a stable one enters as identified."""
    from dataclasses import replace

    from rhc.studies.experiment import Realisation, augmented_model

    real = Realisation(replace(ExperimentConfig(), duration=10.0, disturbance="slides"), 0)
    est = real.estimator("slides")
    stable = est.A_w
    model, _ = augmented_model(real.config, est)
    w = [model.states.index("phi_w"), model.states.index("p_w")]
    assert np.array_equal(model.A[np.ix_(w, w)], stable)
    est._kf.x[:, 0] = (stable * 1.2 / est.spectral_radius).ravel()  # an identification that came out unstable
    model, _ = augmented_model(real.config, est)
    np.testing.assert_allclose(model.A[np.ix_(w, w)], est.A_w * 0.995 / 1.2, rtol=1e-12)


def test_the_named_columns_are_the_motions_and_each_rate_the_central_difference_of_its_angle():
    """``columns()`` (what ``to_csv`` writes): each derivative column is the central difference of its motion
    (``v_dot`` of ``v``, ``p_dot`` of ``p``, ``r_dot`` of ``r``) to 2 % of its scale, on a wave-driven,
    autopilot-steered run, and the motion columns are the state's named columns."""
    sc = scenario("A")
    sim = ShipSimulator(speed=sc.speed, loads=WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, 9)))
    res, _, _ = sim.run(CourseAutopilot(kp=0.5, kd=5.0), 30.0, t0=30.0)
    cols = res.columns()
    for name, col in zip(("u", "v", "p", "r", "phi", "psi"), res.state.T, strict=True):
        np.testing.assert_array_equal(cols[name], col)
    np.testing.assert_array_equal(cols["phi"], res.roll)
    for rate, angle in (("v_dot", "v"), ("p_dot", "p"), ("r_dot", "r")):
        diff = (cols[angle][2:] - cols[angle][:-2]) / (2 * sim.dt)
        scale = np.abs(cols[rate]).max()
        assert scale > 0, rate
        np.testing.assert_allclose(cols[rate][1:-1], diff, atol=0.02 * scale, err_msg=rate)
