"""The control loop survives bad sensors, solver errors and bad arguments (fault-tolerance issue)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from plant import NavalVessel, Rudder, SeaState
from plant import seakeeping as sk
from plant.units import DEG
from rhc import AugmentedModel, RHCController
from rhc.studies.experiment import ExperimentConfig, Realisation

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def real():
    r = Realisation(ExperimentConfig(duration=150.0), 1)
    r.evaluate("open")
    return r


def test_clean_run_raises_no_fault(real):
    """Clean data: no fault of any kind but the iteration budget's (OSQP stops 0.4-1.2 % of case-A steps at
    it), and no fallback but those."""
    ctrl = real.controller("rhc")
    res = real.run_controller(ctrl, "clean", {"controller": "rhc"})
    budget = res.faults["budget_exceeded"]
    assert sum(res.faults.values()) == budget and res.fallbacks == budget < 0.02 * res.command.size


def test_solver_exception_is_a_fallback_and_leaves_a_consistent_state(real):
    ctrl = real.controller("rhc")
    y = real.ident.y[-1]
    good = ctrl.backend.solve

    def boom(*a, **k):
        raise RuntimeError("solver crashed")

    ctrl.backend.solve = boom
    x_before = ctrl.kalman.x
    u = ctrl.step(y, u_prev=0.3)
    assert ctrl.last_used_fallback and ctrl.fault_counts["solver_exception"] == 1
    assert abs(u) <= ctrl.u_max and abs(u - 0.3) <= ctrl.du_max
    assert ctrl.u_prev == u and ctrl.steps == 1
    # The filter was updated and then predicted with the applied command (its prior moved on).
    assert not np.allclose(ctrl.kalman.x, x_before)
    ctrl.backend.solve = good
    ctrl.step(y)
    assert not ctrl.last_used_fallback


def test_the_hand_over_gates_a_corrupt_first_live_frame(real):
    """The RHC handed over from the identification (its filter warmed on the record's last ``warm_up`` s)
    rejects, at its first live step, a frame whose roll is 11 deg off: the whole frame gated, the command the
    one a step without measurement gives."""
    ctrl, blind = real.controller("rhc"), real.controller("rhc")
    u = ctrl.step(real.ident.y[-1] + np.array([0.0, 0.0, 0.2, 0.0]))
    assert ctrl.fault_counts["measurement_gated"] == 4 and sum(ctrl.fault_counts.values()) == 4
    assert u == pytest.approx(blind.step(None), abs=1e-12)


@pytest.mark.parametrize("value", [1e3, 1e9, 1.7e308])
def test_single_corrupted_frame_is_rejected_and_the_loop_recovers(real, value):
    clean = real.run_controller(real.controller("rhc"), "clean", {"controller": "rhc"})
    kind = {1e3: "big_1e3", 1e9: "big_1e9", 1.7e308: "overflow"}[value]
    ctrl = real.controller("rhc")
    res = real.run_controller(ctrl, kind, {"controller": "rhc"}, sensor_faults={40: kind})
    # Every channel is out of range, or (a heading of 1e3 rad is not) the whole frame fails the gate.
    assert res.faults["measurement_out_of_range"] + res.faults["measurement_gated"] == 4
    assert res.fallbacks == res.faults["budget_exceeded"]
    assert np.all(np.isfinite(ctrl.kalman.x))
    open_res = real.results["open"]
    a = 200.0 + 41 * 0.25
    i = (res.t >= a) & (res.t < a + 60)
    red = [sk.reduction(sk.rms(r.roll[i]), sk.rms(open_res.roll[i])) for r in (clean, res)]
    assert abs(red[1] - red[0]) < 3.0


def test_infinite_previous_command_is_an_override_at_the_stop(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    u = ctrl.step([0.0, 0.0, 0.0, 0.0], u_prev=math.inf)
    assert ctrl.u_max - ctrl.du_max <= u <= ctrl.u_max
    u = ctrl.step([0.0, 0.0, 0.0, 0.0], u_prev=-math.inf)
    assert -ctrl.u_max <= u <= -ctrl.u_max + ctrl.du_max
    assert ctrl.fault_counts["u_prev_clipped"] == 2
    ctrl.step([0.0, 0.0, 0.0, 0.0], u_prev=math.nan)
    assert ctrl.fault_counts["u_prev_ignored"] == 1


@pytest.mark.parametrize("u_prev, clipped", [(1.0, 1), (-0.5, 1), (25 * DEG, 0), (-25 * DEG, 0), (0.1, 0)])
def test_a_previous_command_beyond_the_angle_bound_is_clipped_and_counted(beam_model, noise, u_prev, clipped):
    """A finite ``u_prev`` beyond ``+-u_max`` (25 deg) is taken at the bound and counted as ``u_prev_clipped``;
    one on the bound or within it is taken as given, uncounted; the command is then one rate step from it."""
    ctrl = RHCController(beam_model, *noise)
    assert ctrl.u_max == pytest.approx(25 * DEG, rel=1e-15)
    u = ctrl.step([0.0, 0.0, 0.0, 0.0], u_prev=u_prev)
    taken = min(max(u_prev, -ctrl.u_max), ctrl.u_max)
    assert ctrl.fault_counts["u_prev_clipped"] == clipped
    assert abs(u - taken) <= ctrl.du_max and abs(u) <= ctrl.u_max


def test_a_stuck_sensor_repeats_the_last_sample_it_delivered_unspoilt():
    """``FaultySensors`` (noise-free) on a ramp: a stuck sample repeats the last one delivered without a fault,
    through a run of stuck samples and past another kind of fault; the next clean sample is the ramp's own."""
    from plant.sensors.motion import FaultySensors

    sensors = FaultySensors({5: "stuck", 6: "stuck", 7: "bias_phi", 8: "stuck"}, noise_std=(0.0,) * 4, seed=0)
    out = [sensors.measure(0.1 * k, 0.2 * k, 0.3 * k, 0.4 * k) for k in range(10)]
    ramp = [np.array([0.1, 0.2, 0.3, 0.4]) * k for k in range(10)]
    for k in (5, 6, 8):
        np.testing.assert_allclose(out[k], ramp[4], rtol=1e-15, err_msg=f"sample {k}")
    np.testing.assert_allclose(out[7], ramp[7] + [0, 0, 10 * DEG, 0], rtol=1e-15)
    np.testing.assert_allclose(out[9], ramp[9], rtol=1e-15)


def test_project_terminates_out_of_range_and_rejects_nan(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    v = ctrl.project(0.0, 1.0)
    assert v == pytest.approx(ctrl.u_max - ctrl.du_max)
    assert abs(v) <= ctrl.u_max
    with pytest.raises(ValueError, match="finite"):
        ctrl.project(math.nan, 0.0)


def _controller_args(model, noise):
    Q, R = noise
    return {"model": model, "process_noise": Q, "measurement_noise": R}


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"horizon": 10**4}, ValueError, "horizon"),
    ({"horizon": 1000}, ValueError, "horizon"),
    ({"horizon": "10"}, TypeError, "horizon"),
    ({"horizon": True}, TypeError, "horizon"),
    ({"osqp_settings": {"max_iter": 100}}, ValueError, "iteration_budget"),
    ({"osqp_settings": {"time_limit": 0.01}}, ValueError, "time_budget"),
    ({"iteration_budget": 0}, ValueError, "iteration_budget"),
    ({"iteration_budget": 2.5}, ValueError, "iteration_budget"),
    ({"time_budget": -1.0}, ValueError, "time_budget"),
    ({"time_budget": float("nan")}, ValueError, "time_budget"),
    ({"osqp_settings": {"eps_abs": float("nan")}}, ValueError, "eps_abs"),
    ({"osqp_settings": "fast"}, TypeError, "osqp_settings"),
    ({"weights": "x"}, TypeError, "weights"),
    ({"u_max": 10.0}, ValueError, "degrees"),
    ({"rate": 20.0}, ValueError, "degrees"),
    ({"u_max": -0.1}, ValueError, "u_max"),
    ({"u_max": "25"}, TypeError, "u_max"),
    ({"process_noise": np.eye(3)}, ValueError, "process_noise"),
    ({"measurement_noise": np.eye(3)}, ValueError, "measurement_noise"),
    ({"process_noise": "big"}, TypeError, "process_noise"),
    ({"model": "ship"}, TypeError, "model"),
])
def test_bad_controller_arguments_name_the_argument(beam_model, noise, kwargs, exc, match):
    args = _controller_args(beam_model, noise)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        RHCController(**args)


def test_bad_step_and_reset_arguments(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    with pytest.raises(ValueError, match="y must be"):
        ctrl.step(np.zeros((2, 2)))
    with pytest.raises(TypeError, match="y"):
        ctrl.step(["a", "b", "c", "d"])
    with pytest.raises(TypeError, match="u_prev"):
        ctrl.step(np.zeros(4), u_prev=True)
    with pytest.raises(TypeError, match="u_prev"):
        ctrl.step(np.zeros(4), u_prev=1j)
    with pytest.raises(ValueError, match="x0"):
        ctrl.reset(np.zeros(2))
    assert ctrl.steps == 0  # nothing was half-done


def test_bad_model_and_plant_arguments():
    from estimation import ShapingFilterEstimator
    from plant.scenarios import scenario

    Ac, Bc = np.eye(5) * 0.9, np.ones((5, 1))
    with pytest.raises(ValueError, match="Ts"):
        AugmentedModel.build(Ac, Bc, np.eye(2) * 0.5, Ts=0)
    with pytest.raises(ValueError, match="Aw is unstable"):
        AugmentedModel.build(Ac, Bc, np.eye(2) * 1.01)
    with pytest.raises(ValueError, match="states must name"):
        AugmentedModel(np.eye(3), np.ones((3, 1)), np.ones((4, 3)), 0.25)
    with pytest.raises(ValueError, match="C must"):
        AugmentedModel(np.eye(3), np.ones((3, 1)), np.ones((3, 3)), 0.25, ("a", "b", "c"))
    with pytest.raises(ValueError, match="P0"):
        ShapingFilterEstimator(P0=np.nan)
    with pytest.raises(ValueError, match="measurement_noise"):
        ShapingFilterEstimator(measurement_noise=np.nan)
    est = ShapingFilterEstimator()
    for call, match in ((lambda: est.predict([0.0, 0.0], 2.5), "steps"), (lambda: est.theta_average(0), "last"),
                        (lambda: est.settled(window=0), "window")):
        with pytest.raises(ValueError, match=match):
            call()
    with pytest.raises(ValueError, match="Kp"):
        NavalVessel(Kp=5e5)
    with pytest.raises(ValueError, match="degrees"):
        Rudder(stall_angle=10.0)
    with pytest.raises(ValueError, match="cd0"):
        Rudder(cd0=-1.0)
    for gamma in (-1.0, np.nan):
        with pytest.raises(ValueError, match="gamma"):
            SeaState(2.5, 7.5, 90 * DEG, spectrum="jonswap", gamma=gamma)
    with pytest.raises(ValueError, match="fraction_out"):
        scenario("A").sea.band(2)


def test_fault_soak_benchmark_quick(tmp_path):
    """The soak in --quick mode: no exception, violation or non-finite value; recovery per fault kind."""
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "fault_soak.py"), "--quick", "--out", str(tmp_path)],
                   check=True, cwd=ROOT, capture_output=True)
    data = json.loads((tmp_path / "fault_soak.json").read_text())
    soak = data["soak"]
    assert soak["steps"] == 5000
    assert soak["exceptions"] == soak["violations"] == soak["nonfinite_commands"] == soak["nonfinite_states"] == 0
    assert all(v > 0 for v in soak["injected"].values())  # every fault kind was exercised
    for kind, row in data["recovery"].items():
        assert row["violations"] == 0 and row["nonfinite"] == 0, kind
        # Once the roll the fault let build up has decayed (20 s), the loop is as good as a clean one.
        assert abs(row["faulty_settled_pct"] - row["clean_settled_pct"]) < 3.0, kind
        if row["burst_samples"] == 1:
            assert abs(row["faulty_pct"] - row["clean_pct"]) < 3.0, kind


def test_the_gate_rejects_a_20_sigma_innovation_and_passes_a_4_sigma_one(beam_model, noise):
    """The chi-square gate is 6 sigma of the innovation (false-alarm rate 2e-9 per sample): a frame whose roll
    is 20 sigma off the filter's prediction is rejected, one 4 sigma off is used. Sigma here is the stationary
    innovation SD, sqrt(C P C' + R) with P from scipy's DARE (independent of the filter's own solution)."""
    from scipy import linalg

    from estimation.augmented_kf import AugmentedKalmanFilter

    Q, R = noise
    A, B, C = beam_model.A, beam_model.B, beam_model.C
    P = linalg.solve_discrete_are(A.T, C.T, Q, R)
    sd = float(np.sqrt((C @ P @ C.T + R)[2, 2]))
    rng = np.random.default_rng(5)
    x = np.zeros(beam_model.n)
    for spike, expected in ((20.0, 1), (4.0, 0)):
        kf = AugmentedKalmanFilter(A, B, C, Q, R)
        for _ in range(400):  # model-consistent data, so the running innovation variance is about S
            x = A @ x + rng.multivariate_normal(np.zeros(beam_model.n), Q)
            kf.update(C @ x + rng.multivariate_normal(np.zeros(4), R))
            kf.predict(0.0)
        x = A @ x
        y = C @ x
        y[2] = (C @ kf.x)[2] + spike * sd
        y[[0, 1, 3]] = (C @ kf.x)[[0, 1, 3]]
        before = kf.rejections["gated"]
        kf.update(y)
        assert (kf.rejections["gated"] - before > 0) == bool(expected), spike


def test_sensor_noise_covariance_is_the_variance_of_the_noise_it_draws():
    """``Sensors.covariance`` is diag(std^2): the sample covariance of 20000 noisy measurements of a still ship
    equals it within 5 % (4 sigma of the estimate is 4 %)."""
    from plant.sensors.motion import DEFAULT_NOISE_STD, Sensors

    s = Sensors(DEFAULT_NOISE_STD, np.random.default_rng(7))
    sample = np.array([s.measure(0.0, 0.0, 0.0, 0.0) for _ in range(20000)])
    np.testing.assert_allclose(np.diag(np.cov(sample.T)), np.diag(s.covariance), rtol=0.05)
    np.testing.assert_allclose(np.diag(s.covariance), np.square(DEFAULT_NOISE_STD), rtol=1e-12)


@pytest.mark.parametrize("phi, out_of_range", [(1.45, 1), (-1.45, 1), (1.35, 0)])
def test_a_roll_angle_beyond_80_deg_is_out_of_range(beam_model, noise, phi, out_of_range):
    """MEASUREMENT_LIMITS: roll beyond 1.4 rad (80 deg) is a corrupted value, counted as out of range (not
    merely gated); 1.35 rad is a physical, if alarming, roll and is left to the gate."""
    ctrl = RHCController(beam_model, *noise)
    for _ in range(20):
        ctrl.step(np.zeros(4))
    ctrl.step(np.array([0.0, 0.0, phi, 0.0]))
    assert ctrl.fault_counts["measurement_out_of_range"] == out_of_range
    # A channel outside the gate rejects its whole frame (each channel counted).
    assert (ctrl.fault_counts["measurement_gated"] > 0) == (not out_of_range)


def test_the_gate_uses_the_larger_of_the_model_and_running_innovation_variance(beam_model, noise):
    """Where the model underrates the noise (roll sensor noise 4x the R it assumes), an innovation 8 sigma of
    the model's S but about 2 of the running variance is good data and is used, also on the full update path
    (a NaN in another channel of the frame)."""
    from scipy import linalg

    from estimation.augmented_kf import AugmentedKalmanFilter

    Q, R = noise
    A, B, C = beam_model.A, beam_model.B, beam_model.C
    P = linalg.solve_discrete_are(A.T, C.T, Q, R)
    sd = float(np.sqrt((C @ P @ C.T + R)[2, 2]))
    rng = np.random.default_rng(8)
    noisy = np.sqrt(np.diag(R)) * np.array([1.0, 1.0, 4.0, 1.0])
    kf = AugmentedKalmanFilter(A, B, C, Q, R)
    x = np.zeros(beam_model.n)
    for _ in range(600):
        x = A @ x + rng.multivariate_normal(np.zeros(beam_model.n), Q)
        kf.update(C @ x + noisy * rng.standard_normal(4))
        kf.predict(0.0)
    y = C @ kf.x
    y[2] += 8.0 * sd
    y[0] = np.nan
    before = kf.rejections["gated"]
    kf.update(y)
    assert kf.rejections["gated"] == before


def test_the_motion_sensors_default_noise_is_the_documented_one():
    """0.05 deg/s, 0.05 deg/s, 0.05 deg and 0.1 deg (plant.sensors.motion): the sample standard deviations of
    20000 measurements of a still ship lie within 3 % of them (the sample SD's relative error is 1/sqrt(2n) =
    0.5 %), and R is their square."""
    from plant.sensors.motion import Sensors

    want = np.radians([0.05, 0.05, 0.05, 0.1])
    s = Sensors(seed=5)
    np.testing.assert_allclose(s.noise_std, want, rtol=1e-15)
    np.testing.assert_allclose(np.diag(s.covariance), want**2, rtol=1e-15)
    y = np.array([s.measure(0.0, 0.0, 0.0, 0.0) for _ in range(20000)])
    np.testing.assert_allclose(y.std(axis=0), want, rtol=0.03)
    # Noiseless sensors are allowed (R floored at 1e-12 to stay positive definite); a negative SD is not.
    quiet = Sensors(noise_std=(0.0, 0.0, 0.0, 0.0), seed=0)
    np.testing.assert_array_equal(quiet.measure(0.1, 0.2, 0.3, 0.4), [0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(np.diag(quiet.covariance), [1e-12] * 4)
    with pytest.raises(ValueError, match="noise_std must be 4 non-negative numbers"):
        Sensors(noise_std=(0.01, -0.01, 0.01, 0.01))


def test_each_fault_kind_spoils_the_measurement_as_documented():
    """``corrupt`` by hand for every kind of FAULT_KINDS (kinds built at run time, as from a file or the command
    line, so that nothing rests on string interning): roll NaN, all NaN, no measurement, +inf roll, every channel
    1e3 / 1e9 / 1.7e308, the last good sample, negated, +10 deg on roll, the sample 2 s (8 samples) before, the
    previous sample."""
    from plant.sensors.motion import FAULT_KINDS, corrupt

    history = [np.full(4, float(k)) for k in range(12)]
    y, good = history[-1], np.array([7.0, 7.5, 8.0, 8.5])
    nan = math.nan
    want = {"nan_one": [11, 11, nan, 11], "nan_all": [nan] * 4, "none": None, "inf": [11, 11, math.inf, 11],
            "big_1e3": [1e3] * 4, "big_1e9": [1e9] * 4, "overflow": [1.7e308] * 4, "stuck": good,
            "sign_flip": [-11] * 4, "bias_phi": [11, 11, 11 + 10 * math.pi / 180, 11], "delayed": [3] * 4,
            "duplicated": [10] * 4}
    assert set(want) == set(FAULT_KINDS)
    for kind, expected in want.items():
        runtime = "".join(list(kind))
        out = corrupt(y, runtime, history, good)
        if expected is None:
            assert out is None
        else:
            np.testing.assert_array_equal(out, np.asarray(expected, dtype=float), err_msg=kind)
    # Early in a record the delayed and duplicated samples are the first one.
    np.testing.assert_array_equal(corrupt(history[1], "delayed", history[:2], good), history[0])
    np.testing.assert_array_equal(corrupt(history[0], "duplicated", history[:1], good), history[0])


def test_a_fault_of_an_unknown_kind_is_refused_by_name():
    from plant.sensors.motion import FaultySensors

    with pytest.raises(ValueError, match=r"unknown fault kinds \['melted'\]"):
        FaultySensors({3: "stuck", 7: "melted"})
