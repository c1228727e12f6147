"""The load-disturbance model: identification of a known AR load process and its forecasts (forecasting issue)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from estimation import LoadFilterEstimator, ar_companion
from estimation.load_filter import forecast_errors
from plant import NavalVessel, Rudder
from plant.units import DEG
from rhc import AugmentedModel
from rhc.model import ship_load_model

ROOT = Path(__file__).resolve().parents[1]
A_TRUE = np.array([1.70, -0.80])  # poles 0.894 exp(+-0.315 j): 1.26 rad/s at Ts = 0.25 s
SIGMA_E = 0.02
R = np.diag(np.array([0.05, 0.05, 0.05, 0.1]) * DEG) ** 2


def synthetic_record(seed, n=1600):
    """The linear hull driven by an AR(2) roll load and a slow rudder sweep, measured with sensor noise."""
    Ac, Bc, Ec = ship_load_model(NavalVessel(), Rudder(), 7.717)
    rng = np.random.default_rng(seed)
    d, x = np.zeros(n), np.zeros(5)
    y, u = np.empty((n, 4)), 0.02 * np.sin(0.05 * np.arange(n))
    for k in range(n):
        y[k] = x[1:] + rng.standard_normal(4) * np.sqrt(np.diag(R))
        if k >= 2:
            d[k] = A_TRUE @ d[k - 2:k][::-1] + SIGMA_E * rng.standard_normal()
        x = Ac @ x + Bc[:, 0] * u[k] + Ec[:, 0] * d[k]
    return (Ac, Bc, Ec), y, u, d


def poles(a):
    lam = np.linalg.eigvals(ar_companion(a))
    return np.abs(lam[0]), np.abs(np.angle(lam[0])) / 0.25


@pytest.mark.parametrize("seed", range(3))
def test_identification_recovers_a_known_load_process(seed):
    model, y, u, d = synthetic_record(seed)
    est = LoadFilterEstimator(*model, R, (1e-10,) * 5, order=2).fit(y, u)
    # The reconstruction through the hull is close to the true load ...
    assert np.corrcoef(est.loads, d)[0, 1] > 0.995
    # ... and the parameters are those of the process: the pole frequency within 7 %, its radius within 0.05,
    # the driving noise SD within 25 %. The smoothed reconstruction is more regular than the load (errors in
    # the regressors), which biases the radius up by ~0.04, the frequency down by up to 5 % and the noise
    # down by ~18 % on these records; LOAD_NOISE_FACTOR compensates the last in the controller's filter.
    r_true, w_true = poles(A_TRUE)
    r_est, w_est = poles(est.theta)
    assert abs(w_est - w_true) < 0.07 * w_true
    assert abs(r_est - r_true) < 0.05
    assert abs(np.sqrt(est.process_noise_covariance()[0, 0]) - SIGMA_E) < 0.25 * SIGMA_E
    assert est.is_stable


# A slower process, as the yaw moment of quartering seas: poles 0.97 exp(+-0.15 j), 0.6 rad/s.
A_YAW = np.array([1.918, -0.941])


def synthetic_two_load_record(seed, n=1600):
    """The linear hull driven by an AR(2) roll load and an independent AR(2) yaw load (``Ec`` 5x2)."""
    Ac, Bc, Ec = ship_load_model(NavalVessel(), Rudder(), 7.717, yaw=True)
    rng = np.random.default_rng(seed)
    d, x = np.zeros((n, 2)), np.zeros(5)
    y, u = np.empty((n, 4)), 0.02 * np.sin(0.05 * np.arange(n))
    for k in range(n):
        y[k] = x[1:] + rng.standard_normal(4) * np.sqrt(np.diag(R))
        if k >= 2:
            d[k, 0] = A_TRUE @ d[k - 2:k, 0][::-1] + SIGMA_E * rng.standard_normal()
            d[k, 1] = A_YAW @ d[k - 2:k, 1][::-1] + 0.5 * SIGMA_E * rng.standard_normal()
        x = Ac @ x + Bc[:, 0] * u[k] + Ec @ d[k]
    return (Ac, Bc, Ec), y, u, d


def test_identification_recovers_known_roll_and_yaw_loads():
    mats, y, u, d = synthetic_two_load_record(5)
    est = LoadFilterEstimator(*mats, R, (1e-10,) * 5, order=2).fit(y, u)
    assert np.corrcoef(est.loads, d[:, 0])[0, 1] > 0.99
    assert np.corrcoef(est.yaw_loads, d[:, 1])[0, 1] > 0.99  # 0.996 here
    for theta, true in ((est.theta, A_TRUE), (est.yaw_theta, A_YAW)):
        (r_est, w_est), (r_true, w_true) = poles(theta), poles(true)
        assert abs(w_est - w_true) < 0.07 * w_true and abs(r_est - r_true) < 0.05
    assert est.orders == (2, 2) and est.A_d.shape == (4, 4)
    np.testing.assert_allclose(est.A_d[2:, 2:], ar_companion(est.yaw_theta))
    assert np.all(est.A_d[:2, 2:] == 0) and np.all(est.A_d[2:, :2] == 0)
    Q = est.augmented_process_noise()
    assert Q.shape == (9, 9) and Q[5, 5] > 0 and Q[7, 7] > 0 and Q[6, 6] == Q[8, 8] == 0


def test_two_load_model_puts_each_load_into_the_hull_through_its_column():
    Ac, Bc, Ec = ship_load_model(NavalVessel(), Rudder(), 7.717, yaw=True)
    Ad = np.zeros((6, 6))
    Ad[:2, :2], Ad[2:, 2:] = ar_companion(A_TRUE), ar_companion([0.5, 0.2, -0.1, 0.05])
    model = AugmentedModel.build_load(Ac, Bc, Ec, Ad, orders=(2, 4))
    np.testing.assert_array_equal(model.A[:5, 5], Ec[:, 0])
    np.testing.assert_array_equal(model.A[:5, 7], Ec[:, 1])
    assert np.all(model.A[:5, [6, 8, 9, 10]] == 0)
    assert model.states[5:] == ("d_0", "d_1", "n_0", "n_1", "n_2", "n_3")
    same = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, Ad, orders=(2, 4))
    np.testing.assert_array_equal(same.A, model.A)
    with pytest.raises(ValueError, match="orders"):
        AugmentedModel.build_load(Ac, Bc, Ec, Ad, orders=(3, 4))
    with pytest.raises(ValueError, match="orders"):
        AugmentedModel.build_load(Ac, Bc, Ec, Ad)


@pytest.mark.parametrize("order", [2, 6])
def test_parameter_filter_is_filterpys_kalman_filter(order):
    """Stage 2, written out, against filterpy's KalmanFilter predict/update on the same reconstructed loads."""
    from filterpy.kalman import KalmanFilter

    mats, y, u, _ = synthetic_record(3, n=600)
    est = LoadFilterEstimator(*mats, R, order=order).fit(y, u)
    kf = KalmanFilter(dim_x=order, dim_z=1)
    kf.x, kf.P, kf.F = np.zeros((order, 1)), np.eye(order), np.eye(order)
    kf.Q, kf.R = np.eye(order) * est.random_walk, np.array([[est.parameter_noise]])
    d = est.loads
    for k in range(order, d.size):
        kf.predict()
        kf.update(np.array([[d[k]]]), H=d[k - order:k][::-1].reshape(1, order))
        np.testing.assert_allclose(est.history[k - order], kf.x[:, 0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(est.theta, kf.x[:, 0], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(est.covariance, kf.P, rtol=1e-8, atol=1e-15)


def test_auto_order_is_one_roll_period_of_samples():
    """order="auto" is ORDER_PERIODS = 1.5 natural roll periods of the hull in samples, rounded up: for the naval
    vessel at 7.717 m/s, 1.5 x 2 pi / omega_n (continuous linearisation) / 0.25 s = 1.5 x 21.97 -> 33."""
    from estimation.load_filter import MAX_AUTO_ORDER, MIN_ORDER, ORDER_PERIODS, derived_order, order_for_period
    from plant.hulls.linearize import roll_mode

    assert (ORDER_PERIODS, MIN_ORDER, MAX_AUTO_ORDER) == (1.5, 2, 80)
    model, y, u, _ = synthetic_record(0)
    period = 2 * np.pi / roll_mode(NavalVessel(), Rudder(), 7.717)[0] / 0.25
    assert 21 < period < 22
    assert derived_order(model[0]) == 33 == int(np.ceil(1.5 * period))
    assert LoadFilterEstimator(*model, R, (1e-10,) * 5).fit(y, u).order == 33
    assert (order_for_period(1.0), order_for_period(22.0), order_for_period(22.01), order_for_period(500)) == (
        2, 33, 34, 80)
    # A record too short for 10 q + 10 samples fits the order it can: 150 samples -> AR(14).
    assert LoadFilterEstimator(*model, R, (1e-10,) * 5).fit(y[:150], u[:150]).order == 14


def test_a_high_order_fit_of_an_ar2_load_forecasts_as_the_process_does():
    """Fitted with the derived AR(33), a true AR(2) load's forecasts match the process's own to a few percent
    of the load's SD over 12 steps: the extra coefficients stay small."""
    model, y, u, d = synthetic_record(0)
    est = LoadFilterEstimator(*model, R, (1e-10,) * 5).fit(y, u)
    e_fit = forecast_errors(est.loads, est.theta, 12)
    e_true = forecast_errors(est.loads, A_TRUE, 12)
    rms = np.sqrt(np.mean(e_fit**2, axis=0)), np.sqrt(np.mean(e_true**2, axis=0))
    assert np.all(rms[0] <= rms[1] * 1.02)          # in sample, the larger model forecasts no worse
    assert np.max(np.abs(rms[0] - rms[1])) < 0.1 * np.std(d)


def test_bad_arguments_name_the_argument():
    model, y, u, _ = synthetic_record(0, n=200)
    with pytest.raises(ValueError, match="order"):
        LoadFilterEstimator(*model, R, (0,) * 5, order=0)
    with pytest.raises(ValueError, match="measurement_noise"):
        LoadFilterEstimator(*model, np.eye(3), (0,) * 5)
    with pytest.raises(ValueError, match="fit"):
        _ = LoadFilterEstimator(*model, R, (0,) * 5).theta
    with pytest.raises(ValueError, match="y must be"):
        LoadFilterEstimator(*model, R, (0,) * 5).fit(y[:, :3], u)


def test_load_model_forecasts_case_a_better_than_the_slides_model(tmp_path):
    """The prediction-error benchmark in --quick mode (case A open loop, realisation 0): k = 4..10."""
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "prediction_error.py"), "--quick", "--out",
                    str(tmp_path)], check=True, cwd=ROOT, capture_output=True)
    summary = json.loads((tmp_path / "prediction_error.json").read_text())["summary"]["A"]
    slides, load, none = (np.array(summary[m]["roll"]) for m in ("slides", "load", "none"))
    assert np.all(load[3:10] < slides[3:10])
    assert np.all(load[3:10] < none[3:10])
    assert (tmp_path / "prediction_error.png").exists()


def test_model_step_timing_benchmark_runs(tmp_path):
    """The step-time benchmark in --quick mode (its figures are printed, not asserted: the machine is shared)."""
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "model_step_timing.py"), "--quick", "--out",
                    str(tmp_path)], check=True, cwd=ROOT, capture_output=True)
    data = json.loads((tmp_path / "model_step_timing.json").read_text())
    best = {k: min(v) for k, v in data["medians_s"].items()}
    # The ratio it prints is the one of its fastest medians, and a step of either model fits well inside the
    # 0.25 s period (a tenth of it, on a shared machine).
    assert data["ratio"] == pytest.approx(best["load"] / best["slides"], rel=1e-12)
    assert 0 < best["slides"] < 0.025 and 0 < best["load"] < 0.025


def test_build_load_takes_a_flat_load_column_and_refuses_a_misshapen_one():
    """Ec may be given as the 5 entries of its one column (the same model as the 5x1 column); a 3x2 array is no
    load input of a 5-state hull."""
    from rhc.model import AugmentedModel, ship_load_model

    Ac, Bc, E = ship_load_model(NavalVessel(), Rudder(), 7.717)
    Ad = ar_companion([0.9, -0.2])
    column = AugmentedModel.build_load(Ac, Bc, E.reshape(5, 1), Ad)
    flat = AugmentedModel.build_load(Ac, Bc, E.ravel(), Ad)
    np.testing.assert_array_equal(flat.A, column.A)
    with pytest.raises(ValueError, match="Ec must be 5x1"):
        AugmentedModel.build_load(Ac, Bc, np.ones((3, 2)), Ad)


def test_the_slides_model_measures_the_sum_of_ship_and_wave_motion():
    """Slides eq. (9): y = [p_c + p_w, r, phi_c + phi_w, psi] - the measurement rows by hand over the states."""
    from conftest import AW_BEAM

    from rhc.model import AugmentedModel

    m = AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    want = np.zeros((4, m.n))
    for row, names in enumerate((("p_c", "p_w"), ("r",), ("phi_c", "phi_w"), ("psi",))):
        for name in names:
            want[row, m.index(name)] = 1.0
    np.testing.assert_array_equal(m.C, want)


def test_a_flat_load_input_is_taken_column_by_column_and_one_explicit_order_is_the_roll_load_alone():
    """``Ec`` given flat: 5 numbers are the roll column, 10 the two columns row by row (``reshape(5, -1)``);
    ``for_ship_load`` with one explicit order is the roll-load model it builds without ``orders``."""
    Ac, Bc, E = ship_load_model(NavalVessel(), Rudder(), 7.717, yaw=True)
    Ad1, Ad2 = np.array([[0.9]]), np.diag([0.9, 0.8])
    one = AugmentedModel.build_load(Ac, Bc, E[:, :1], Ad1, 0.25)
    np.testing.assert_array_equal(AugmentedModel.build_load(Ac, Bc, E[:, 0], Ad1, 0.25).A, one.A)
    two = AugmentedModel.build_load(Ac, Bc, E, Ad2, 0.25, (1, 1))
    np.testing.assert_array_equal(AugmentedModel.build_load(Ac, Bc, E.ravel(), Ad2, 0.25, (1, 1)).A, two.A)
    v, r = NavalVessel(), Rudder()
    implicit = AugmentedModel.for_ship_load(v, r, 7.717, Ad1)
    explicit = AugmentedModel.for_ship_load(v, r, 7.717, Ad1, orders=(1,))
    np.testing.assert_array_equal(explicit.A, implicit.A)
    assert explicit.states == implicit.states
    for orders in ((2,), (1, 1, 0), (2, 0)):
        with pytest.raises(ValueError, match="orders must give one AR order per load column of Ec"):
            AugmentedModel.build_load(Ac, Bc, E, Ad2, 0.25, orders)


def test_a_record_too_short_for_the_order_is_refused_with_the_number_needed_and_periods_default_to_0_25_s():
    """``fit`` needs ``10 q + 10`` samples for AR(q): 29 are refused for AR(2), naming 30;
    ``continuous_frequencies()`` reads the poles at the documented period 0.25 s."""
    Ac, Bc, Ec = ship_load_model(NavalVessel(), Rudder(), 7.717)
    est = LoadFilterEstimator(Ac, Bc, Ec, np.eye(4) * 1e-8, order=2)
    with pytest.raises(ValueError, match="need at least 30 samples, got 29"):
        est.fit(np.zeros((29, 4)), np.zeros(29))
    model, y, u, _ = synthetic_record(0, 400)
    est = LoadFilterEstimator(*model, R, (1e-10,) * 5, order=2).fit(y, u)
    lam = np.linalg.eigvals(ar_companion(est.theta)).astype(complex)
    np.testing.assert_allclose(est.continuous_frequencies(), np.abs(np.log(lam)) / 0.25, rtol=1e-12)


def test_the_estimator_takes_a_flat_load_input_column_by_column():
    """5 numbers are the roll column, 10 the roll and yaw columns row by row, as ``build_load`` takes them."""
    Ac, Bc, E = ship_load_model(NavalVessel(), Rudder(), 7.717, yaw=True)
    np.testing.assert_array_equal(LoadFilterEstimator(Ac, Bc, E[:, 0], R).Ec, E[:, :1])
    np.testing.assert_array_equal(LoadFilterEstimator(Ac, Bc, E.ravel(), R).Ec, E)
    with pytest.raises(ValueError, match="Ac, Bc, Ec must be"):
        LoadFilterEstimator(Ac, Bc, np.ones(7), R)


def test_the_load_noise_is_the_residual_variance_with_the_fitted_coefficients_taken_off():
    """``process_noise_covariance``: ``e^T e / (n - q)`` of the one-step residuals, the unbiased variance of a
    least-squares fit of ``q`` coefficients to ``n`` residuals, in the first entry of the load's ``q x q``
    block and zero elsewhere; an AR(2) fit's residuals are recomputed here from the loads and coefficients."""
    model, y, u, _ = synthetic_record(0, n=1200)
    est = LoadFilterEstimator(*model, R, (1e-10,) * 5, order=2).fit(y, u)
    d, theta = est.loads, est.theta
    e = d[2:] - theta[0] * d[1:-1] - theta[1] * d[:-2]
    np.testing.assert_allclose(est.residuals(), e, rtol=1e-10, atol=1e-14)
    Q = est.process_noise_covariance()
    want = np.zeros((2, 2))
    want[0, 0] = e @ e / (e.size - 2)
    np.testing.assert_allclose(Q, want, rtol=1e-10, atol=0)


@pytest.mark.parametrize("Ts", [0.25, 0.5])
def test_peak_frequency_is_the_ar2_spectral_peak(Ts):
    """For AR(2), 1 / |1 - a1 e^{-jwT} - a2 e^{-2jwT}|^2 peaks where cos(wT) = a1 (a2 - 1) / (4 a2), within the
    1000-point grid's spacing; an AR(4)'s peak is that of scipy's ``freqz`` of ``1 / A(z)`` on the same grid."""
    from scipy.signal import freqz

    model, y, u, _ = synthetic_record(0)
    est = LoadFilterEstimator(*model, R, (1e-10,) * 5, order=2).fit(y, u)
    a1, a2 = est.theta
    expected = math.acos(a1 * (a2 - 1) / (4 * a2)) / Ts
    assert est.peak_frequency(Ts) == pytest.approx(expected, abs=(math.pi / Ts - 0.02) / 999)
    est4 = LoadFilterEstimator(*model, R, (1e-10,) * 5, order=4).fit(y, u)
    w = np.linspace(0.02, math.pi / Ts, 1000)
    _, h = freqz([1.0], np.concatenate(([1.0], -est4.theta)), worN=w * Ts)
    assert est4.peak_frequency(Ts) == w[np.argmax(np.abs(h))]
