"""Shaping-filter identification (slides (5)) and the augmented Kalman filter (slides (17)-(18))."""

import control
import numpy as np
import pytest
from scipy import stats

from estimation import AugmentedKalmanFilter, ShapingFilterEstimator
from plant import NavalVessel, Rudder, WaveRealisation, encounter_roll_spectrum, roll_disturbance, scenario

A_TRUE = np.array([[0.9663, 0.2458], [-0.2637, 0.9575]])
SW_TRUE = np.array([[1e-5, 2e-6], [2e-6, 4e-5]])


def synthetic_record(seed, n=801, A=A_TRUE, Sw=SW_TRUE):
    rng = np.random.default_rng(seed)
    L = np.linalg.cholesky(Sw)
    x = np.zeros(2)
    out = np.empty((n, 2))
    for k in range(n):
        out[k] = x
        x = A @ x + L @ rng.normal(size=2)
    return out


@pytest.mark.parametrize("seed", range(5))
def test_synthetic_identification_recovers_theta_and_noise(seed):
    est = ShapingFilterEstimator()
    for phi, p in synthetic_record(seed):
        est.update(p=p, phi=phi)
    assert est.n_samples == 800
    assert np.abs(est.theta - A_TRUE.ravel()).max() < 0.03
    Sw = est.process_noise_covariance()
    assert np.linalg.norm(Sw - SW_TRUE) / np.linalg.norm(SW_TRUE) < 0.2
    assert est.settled()
    np.testing.assert_allclose(est.theta_average(10), np.mean(est.history[-10:], axis=0))


def test_nan_samples_are_skipped_and_counted():
    rec = synthetic_record(0)
    rec[100:110, 0] = np.nan
    rec[300, 1] = np.inf
    est = ShapingFilterEstimator()
    for phi, p in rec:
        est.update(p=p, phi=phi)
    assert est.skipped == 11
    assert np.all(np.isfinite(est.theta))
    assert np.abs(est.theta - A_TRUE.ravel()).max() < 0.03


def test_update_takes_keywords_only():
    with pytest.raises(TypeError):
        ShapingFilterEstimator().update(0.1, 0.2)


def test_unstable_estimate_is_reported_not_returned():
    est = ShapingFilterEstimator()
    grow = np.array([[1.02, 0.25], [-0.25, 1.02]])
    x = np.array([1e-3, 0.0])
    for _ in range(300):
        est.update(phi=x[0], p=x[1])
        x = grow @ x
    assert not est.is_stable
    with pytest.raises(ValueError, match="unstable"):
        est.stable_A_w()


def test_n_step_predictor_is_matrix_power():
    est = ShapingFilterEstimator(theta0=A_TRUE.ravel(), P0=1e-12)
    x = np.array([0.1, -0.02])
    np.testing.assert_allclose(est.predict(x, 5), np.linalg.matrix_power(A_TRUE, 5) @ x, rtol=1e-9)
    np.testing.assert_allclose(est.predict(x, 0), x)


@pytest.mark.parametrize("seed", range(3))
def test_beam_sea_identification_matches_roll_spectrum_peak(seed):
    sc = scenario("A")
    vessel, rudder = NavalVessel(), Rudder()
    t = np.arange(0.0, 200.0, 0.25)
    r = WaveRealisation.sample(sc.sea, sc.speed, seed)
    phi, p = roll_disturbance(r, t, vessel, rudder)
    rng = np.random.default_rng(seed)
    phi_m = phi + rng.normal(0, np.deg2rad(0.05), phi.size)
    p_m = p + rng.normal(0, np.deg2rad(0.05), p.size)
    est = ShapingFilterEstimator()
    for a, b in zip(phi_m, p_m, strict=True):
        est.update(phi=a, p=b)
    assert est.is_stable
    grid, s = encounter_roll_spectrum(vessel, rudder, sc.speed, sc.sea, np.linspace(0.01, 2.5, 500))
    peak = grid[np.argmax(s)]
    assert est.continuous_frequencies()[0] == pytest.approx(peak, rel=0.15)
    err5 = est.prediction_error(phi_m, p_m, 5)[:, 0]
    assert np.sqrt(np.mean(err5**2)) < 0.5 * np.std(phi_m)


def random_augmented(rng):
    from rhc import AugmentedModel

    Ac = np.eye(5) + 0.05 * rng.normal(size=(5, 5))
    Ac *= 0.97 / max(abs(np.linalg.eigvals(Ac)))
    Bc = rng.normal(size=(5, 1))
    model = AugmentedModel.build(Ac, Bc, A_TRUE)
    Gq = rng.normal(size=(7, 7)) * 0.1
    Q = Gq @ Gq.T + 1e-3 * np.eye(7)
    R = np.diag(rng.uniform(0.01, 0.1, 4))
    return model, Q, R


def test_nees_and_nis_within_chi_square_bounds():
    rng = np.random.default_rng(7)
    model, Q, R = random_augmented(rng)
    runs, steps, n, p = 40, 150, 7, 4
    LQ, LR = np.linalg.cholesky(Q), np.linalg.cholesky(R)
    nees = np.zeros((runs, steps))
    nis = np.zeros((runs, steps))
    for run in range(runs):
        kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R)
        P0 = kf.P
        x = np.linalg.cholesky(P0) @ rng.normal(size=n)
        for k in range(steps):
            y = model.C @ x + LR @ rng.normal(size=p)
            kf.update(y)
            e = x - kf.x
            nees[run, k] = e @ np.linalg.solve(kf.P, e)
            nu = kf.innovation
            nis[run, k] = nu @ np.linalg.solve(kf.innovation_covariance, nu)
            u = rng.normal()
            kf.predict(u)
            x = model.A @ x + model.B[:, 0] * u + LQ @ rng.normal(size=n)
    lo_x, hi_x = stats.chi2.ppf([0.025, 0.975], runs * n) / runs
    lo_y, hi_y = stats.chi2.ppf([0.025, 0.975], runs * p) / runs
    inside_x = np.mean((nees.mean(0) > lo_x) & (nees.mean(0) < hi_x))
    inside_y = np.mean((nis.mean(0) > lo_y) & (nis.mean(0) < hi_y))
    assert inside_x > 0.9 and inside_y > 0.9
    assert abs(nees.mean() / n - 1) < 0.05 and abs(nis.mean() / p - 1) < 0.05


def test_steady_state_gain_matches_dlqe():
    rng = np.random.default_rng(1)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, P0=np.eye(7))
    L_pred, P_pred, _ = control.dlqe(model.A, np.eye(7), model.C, Q, R)
    # dlqe gives the predictor-form gain A L of the filter-form gain L of slides (18).
    np.testing.assert_allclose(L_pred, model.A @ kf.steady_state_gain(), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(P_pred, kf.steady_state_prior_covariance, rtol=1e-6, atol=1e-9)
    for _ in range(300):
        kf.update(np.zeros(4))
        kf.predict(0.0)
    np.testing.assert_allclose(kf.gain, kf.steady_state_gain(), rtol=1e-6, atol=1e-9)


def test_partial_and_missing_measurements_never_propagate_nan():
    rng = np.random.default_rng(2)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R)
    P0 = kf.P
    kf.update([0.1, np.nan, 0.2, np.nan])
    assert np.all(np.isfinite(kf.x)) and kf.partial_updates == 1
    # A partial update equals a full update with the missing channels' noise made infinite.
    ref = AugmentedKalmanFilter(model.A, model.B, model.C, Q, np.diag(np.diag(R) * [1, 1e12, 1, 1e12]), P0=P0)
    ref.update([0.1, 0.0, 0.2, 0.0])
    np.testing.assert_allclose(kf.x, ref.x, rtol=1e-6, atol=1e-9)
    P_before = kf.P
    kf.update([np.nan] * 4)
    kf.update(None)
    assert kf.skipped_updates == 2
    np.testing.assert_array_equal(kf.P, P_before)
    with pytest.raises(ValueError, match="4 entries"):
        kf.update([1.0, 2.0])
    with pytest.raises(ValueError, match="u must be finite"):
        kf.predict(np.nan)


def test_stationary_fast_path_equals_the_full_recursion():
    from filterpy.kalman import KalmanFilter

    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    # Random measurements do not fit the model: without the gate, as filterpy's recursion.
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, gate=np.inf)
    ref = KalmanFilter(dim_x=7, dim_z=4, dim_u=1)
    ref.F, ref.B, ref.H, ref.Q, ref.R = model.A, model.B, model.C, Q, R
    ref.x, ref.P = np.zeros((7, 1)), kf.P
    assert kf.stationary
    for k in range(200):
        y = rng.normal(size=4)
        if 50 <= k < 55:
            y[1] = np.nan  # partial updates leave the stationary regime for a while
        kf.update(y)
        ok = np.isfinite(y)
        ref.update(y[ok].reshape(-1, 1), R=R[np.ix_(ok, ok)], H=model.C[ok])
        np.testing.assert_allclose(kf.x, ref.x[:, 0], rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(kf.P, ref.P, rtol=1e-8, atol=1e-12)
        u = rng.normal()
        kf.predict(u)
        ref.predict(u=np.array([[u]]))
        if k % 10 == 0:  # reading the prior applies the deferred prediction; otherwise the update fuses it
            np.testing.assert_allclose(kf.x, ref.x[:, 0], rtol=1e-8, atol=1e-10)
    assert kf.stationary and kf.partial_updates == 5


def test_the_filter_refuses_covariances_and_limits_that_are_not_what_they_must_be():
    """Q positive semidefinite (an eigenvalue of -1e-14 is rounding, -1e-3 is not), R positive definite (a zero
    eigenvalue is refused), limits ``p`` positive numbers (0, one too many or one too few refused), ``u`` a
    real number (a bool or a string is a TypeError)."""
    rng = np.random.default_rng(5)
    model, Q, R = random_augmented(rng)
    A, B, C = model.A, model.B, model.C
    V = np.linalg.qr(rng.normal(size=(7, 7)))[0]
    for lo, ok in ((-1e-14, True), (-1e-3, False)):
        Qi = V @ np.diag([lo, *np.linspace(0.01, 1.0, 6)]) @ V.T
        Qi = 0.5 * (Qi + Qi.T)
        if ok:
            AugmentedKalmanFilter(A, B, C, Qi, R)
        else:
            with pytest.raises(ValueError, match="Q must be positive semidefinite"):
                AugmentedKalmanFilter(A, B, C, Qi, R)
    with pytest.raises(ValueError, match="R must be positive definite"):
        AugmentedKalmanFilter(A, B, C, Q, np.diag([0.05, 0.0, 0.05, 0.05]))
    for limits in ([1.0, 1.0, 0.0, 1.0], [1.0] * 5, [1.0] * 3):
        with pytest.raises(ValueError, match="limits must be 4 positive numbers"):
            AugmentedKalmanFilter(A, B, C, Q, R, limits=limits)
    kf = AugmentedKalmanFilter(A, B, C, Q, R, limits=[1.0, 1.0, np.inf, 2.0])
    assert (kf.skipped_updates, kf.partial_updates) == (0, 0)
    for u in (True, "0.1", None):
        with pytest.raises(TypeError, match="u must be a real number"):
            kf.predict(u)
    kf.predict(np.float32(0.1))
    kf.predict(2)


def test_the_gate_s_yardstick_is_the_running_innovation_variance():
    """Each channel's innovation variance runs as ``v <- v + a (nu^2 - v)`` with ``a = max(1/k, 1/240)`` over
    the ``k``-th update since the reset, from the innovation covariance's diagonal: recomputed here from the
    innovations the filter reports, over 400 updates (past the 240-sample memory), on both paths."""
    rng = np.random.default_rng(9)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, gate=1e12)  # open, but on (inf skips it)
    v = np.diag(kf.innovation_covariance).copy()
    for k in range(1, 401):
        y = rng.normal(scale=0.1, size=4)
        if k == 100:
            y[2] = np.nan  # one partial update (the slow path), whose missing channel keeps its variance
        kf.update(y)
        nu2 = kf.innovation**2
        a = max(1.0 / k, 1.0 / 240)
        v = np.where(np.isfinite(y), v + a * (nu2 - v), v)
        kf.predict(float(rng.normal(scale=0.01)))
    np.testing.assert_allclose(kf._nu_var, v, rtol=1e-10)


def test_a_channel_rejected_reinit_after_times_in_a_row_restarts_the_filter_inflated():
    """``REINIT_AFTER`` = 8: the 8th consecutive rejection of a channel (here out of range) re-initialises from
    the usable channels, not the 7th nor the 9th; the restart's covariance is ``REINIT_INFLATION`` = 10 times
    the steady-state prior, so the filter is not stationary until it has converged again."""
    from estimation.augmented_kf import REINIT_AFTER, REINIT_INFLATION

    assert (REINIT_AFTER, REINIT_INFLATION) == (8, 10.0)
    rng = np.random.default_rng(2)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    for y in (None, np.array([0.01, 0.01, 0.02, 0.03])):  # a skipped update, which the restart carries over
        kf.update(y)
        kf.predict(0.0)
    counts = []
    for _ in range(10):
        kf.update(np.array([5.0, 0.01, 0.02, 0.03]))  # channel 0 beyond its 1.0 limit
        counts.append(kf.rejections["reinitialised"])
        kf.predict(0.0)
    assert counts.index(1) == REINIT_AFTER - 1
    kept = (kf.skipped_updates, kf.partial_updates, dict(kf.rejections))
    assert kept[0] == 1 and kept[1] == 10
    kf.reinitialise(np.array([0.01, 0.02, 0.03, 0.04]))
    assert (kf.skipped_updates, kf.partial_updates) == kept[:2]
    assert kf.rejections == {**kept[2], "reinitialised": kept[2]["reinitialised"] + 1}
    from scipy import linalg

    prior = linalg.solve_discrete_are(model.A.T, model.C.T, Q, R)  # the steady-state prior, from scipy
    np.testing.assert_allclose(kf.P, REINIT_INFLATION * prior, rtol=1e-8)
    assert not kf.stationary


def test_a_gated_frame_leaves_the_running_innovation_variance_alone():
    """After the gate opens (``reinit_after`` samples), an outlier frame is gated whole and the yardstick
    ``_nu_var`` is what it was, so the same outlier next time is gated again: on the slow path (noisy frames)
    and on the stationary fast path (exact frames before it; an outlier in every channel, each checked)."""
    rng = np.random.default_rng(3)
    model, Q, R = random_augmented(rng)
    for clean in ("noisy", "exact"):  # the slow path, and the stationary fast path (zero innovations)
        kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R)
        for _ in range(30):
            kf.update(rng.normal(scale=0.05, size=4) if clean == "noisy" else np.zeros(4))
            kf.predict(0.0)
        assert clean == "noisy" or (kf.stationary and kf.rejections["gated"] == 0)
        gated = kf.rejections["gated"]
        before = list(kf._nu_var)
        outlier = np.array([0.0, 0.0, 50.0, 0.0]) if clean == "noisy" else np.full(4, 50.0)
        kf.update(outlier)
        assert kf.rejections["gated"] == gated + 4 and kf._nu_var == before, clean
        assert kf.last_rejected.tolist() == [True] * 4
        kf.predict(0.0)
        kf.update(outlier)
        assert kf.rejections["gated"] == gated + 8


@pytest.mark.parametrize("y_shape, u_shape", [((5, 4), (4,)), ((4, 4), (5,)), ((5, 5), (5,)), ((5, 3), (5,)),
                                              ((5,), (5,)), ((5, 4, 1), (5,))])
def test_run_refuses_a_record_whose_measurements_and_commands_do_not_pair_up(y_shape, u_shape):
    """``run`` takes ``n`` rows of the 4 measurements and ``n`` commands; any other pairing (a row more, a row
    fewer, a channel more or fewer, a vector, a third axis) is refused, saying so, before any update."""
    model, Q, R = random_augmented(np.random.default_rng(5))
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R)
    with pytest.raises(ValueError, match=r"y must be \(n, 4\) and u \(n,\), got "):
        kf.run(np.zeros(y_shape), np.zeros(u_shape))
    assert kf._since_reset == 0 and not kf.x.any()


def test_a_dropout_starts_a_new_regressor_pair():
    """Ten samples with the 6th missing: pairs (0,1)..(3,4) and (6,7)..(8,9), 4 + 3 = 7, none across the gap."""
    est = ShapingFilterEstimator(Ts=0.25)
    for k in range(10):
        est.update(p=np.nan if k == 5 else 0.01 * k, phi=0.02 * k)
    assert est.n_samples == 7 and est.skipped == 1


def test_last_rejected_names_the_channels_left_out():
    rng = np.random.default_rng(6)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    kf.update(np.array([np.nan, 0.0, 0.0, 0.0]))
    assert kf.last_rejected.tolist() == [True, False, False, False]
    kf.predict(0.0)
    kf.update(np.array([0.0, 0.0, 0.0, 3.0]))  # beyond its limit
    assert kf.last_rejected.tolist() == [False, False, False, True]
    kf.predict(0.0)
    kf.update(np.zeros(4))
    assert kf.last_rejected.tolist() == [False] * 4


def test_the_shaping_filter_starts_from_the_documented_guess_and_refuses_bad_arguments():
    """theta0 defaults to [1, 0, 0, 1] (A_w = I, a random walk: no sea assumed); Ts must be a positive finite
    period; ``theta_average`` needs at least 1 estimate, ``settled`` a window of at least 1 and a positive
    tolerance."""
    est = ShapingFilterEstimator()
    np.testing.assert_array_equal(est.theta, [1.0, 0.0, 0.0, 1.0])
    for Ts in (-0.25, 0.0, float("nan"), float("inf"), "0.25"):
        with pytest.raises(ValueError, match="Ts must be a positive sampling period in s"):
            ShapingFilterEstimator(Ts=Ts)
    with pytest.raises(ValueError, match="last must be an integer >= 1, got 0"):
        est.theta_average(last=0)
    for tol in (0.0, -0.5):
        with pytest.raises(ValueError, match="tol must be positive"):
            est.settled(tol=tol)
    assert est.settled(window=1) is False  # no history yet: a window of 1 is allowed


def test_settled_compares_the_newest_estimate_with_the_one_window_samples_before():
    """With a hand-made history whose parameters move by 0.004 per sample for the last 3 samples and 1.0 before:
    over a window of 1 the change is 0.004 (settled at tol 5e-3), over 3 it is 0.012, over 4 it is 1.012, and
    a window as long as the history is never settled."""
    est = ShapingFilterEstimator()
    est.history = [np.full(4, v) for v in (0.0, 1.0, 1.004, 1.008, 1.012)]
    assert est.settled(window=1, tol=5e-3)
    assert not est.settled(window=3, tol=5e-3)
    assert est.settled(window=3, tol=0.0121) and not est.settled(window=3, tol=0.0119)
    assert est.settled(window=4, tol=1.013) and not est.settled(window=4, tol=1.011)
    assert not est.settled(window=5, tol=10.0) and not est.settled(window=10, tol=10.0)


def test_the_shaping_filters_residual_statistics_by_hand():
    """After 6 samples (5 regressor pairs) the process-noise covariance is the residuals' e'e / (5 - 2) with
    the current A_w, and the k-step prediction error is x_{k+steps} - A_w^steps x_k, both worked in numpy; a
    theta0 that is not 4 finite numbers is refused."""
    est = ShapingFilterEstimator()
    phi = np.array([0.01, 0.02, 0.015, -0.005, -0.02, -0.01])
    p = np.array([0.004, 0.001, -0.003, -0.006, 0.0, 0.005])
    for a, b in zip(p, phi, strict=True):
        est.update(p=a, phi=b)
    X = np.column_stack([phi, p])
    e = X[1:] - X[:-1] @ est.A_w.T
    np.testing.assert_allclose(est.process_noise_covariance(), e.T @ e / 3, rtol=1e-12)
    M = est.A_w @ est.A_w
    np.testing.assert_allclose(est.prediction_error(phi, p, 2), X[2:] - X[:-2] @ M.T, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(est.prediction_error(phi, p, 0), np.zeros((6, 2)), atol=0)
    for bad in ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0, float("nan")]):
        with pytest.raises(ValueError, match="theta0 must be 4 finite numbers"):
            ShapingFilterEstimator(theta0=bad)
    assert ShapingFilterEstimator(Ts=0.5).Ts == 0.5


def _faulty_record(kf, rng, n: int, out_of_range_at: int) -> None:
    """``n`` samples of noise through ``kf``: sample 5 missing, channel 1 of sample 12 NaN, channel 2 of sample
    ``out_of_range_at`` beyond its limit of 1."""
    for k in range(n):
        y = None if k == 5 else rng.normal(scale=0.05, size=4)
        if k == 12:
            y[1] = np.nan
        if k == out_of_range_at:
            y[2] = 3.0
        kf.update(y)
        kf.predict(float(rng.normal(scale=0.01)))


def test_clear_counters_zeroes_the_counts_and_keeps_the_estimate_and_the_screening():
    """After a record with a skipped update, a dropout and an out-of-range value, ``clear_counters`` zeroes
    ``skipped_updates``, ``partial_updates`` and every kind of ``rejections``, and keeps the estimate, its
    covariance, the running innovation variance and the samples since the reset: what the hand-over needs."""
    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    _faulty_record(kf, rng, 40, 20)
    assert kf.skipped_updates == 1 and kf.partial_updates > 0
    assert kf.rejections["nonfinite"] == 1 and kf.rejections["out_of_range"] == 1
    x, P, nu_var, since = kf.x, kf.P, list(kf._nu_var), kf._since_reset
    kf.clear_counters()
    assert kf.skipped_updates == kf.partial_updates == 0 and set(kf.rejections.values()) == {0}
    np.testing.assert_array_equal(kf.x, x)
    np.testing.assert_array_equal(kf.P, P)
    assert kf._nu_var == nu_var and kf._since_reset == since == 39


def test_a_reset_restarts_the_estimate_and_every_count_each_time():
    """``reset()`` (as its docstring says): the estimate zero with the steady-state prior covariance, the
    counters and the rejected channels from zero, the samples since the reset from zero; and so after every
    faulty record, not only the first (here two, each with a skipped update, a dropout and an out-of-range
    value); ``reset(x0, P0)`` starts from those."""
    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    prior = kf.P.copy()
    for _ in range(2):
        _faulty_record(kf, rng, 30, 29)
        assert (kf.skipped_updates, kf.rejections["nonfinite"], kf.rejections["out_of_range"]) == (1, 1, 1)
        assert kf.last_rejected[2] and kf._since_reset == 29
        kf.reset()
        assert kf.skipped_updates == kf.partial_updates == 0 and set(kf.rejections.values()) == {0}
        assert not kf.last_rejected.any() and kf._since_reset == 0
        np.testing.assert_array_equal(kf.x, np.zeros(model.A.shape[0]))
        np.testing.assert_array_equal(kf.P, prior)
    x0, P0 = np.full(model.A.shape[0], 0.01), 2.0 * prior
    kf.reset(x0, P0)
    np.testing.assert_array_equal(kf.x, x0)
    np.testing.assert_array_equal(kf.P, P0)


def test_a_stuck_channel_counts_one_rejection_per_sample_across_its_restarts():
    """A channel stuck beyond its limit for 20 samples: 20 out-of-range rejections, one per sample (the sample
    that triggers a restart is screened again after it and not counted twice), and a restart once the channel
    has been rejected ``reinit_after`` = 8 times in a row: at sample 8, and at sample 15 (the triggering sample
    is the first of the next run)."""
    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    restarts = []
    for k in range(1, 21):
        y = rng.normal(scale=0.05, size=4)
        y[2] = 3.0
        kf.update(y)
        kf.predict(0.0)
        assert kf.rejections["out_of_range"] == k
        if kf.rejections["reinitialised"] > len(restarts):
            restarts.append(k)
    assert restarts == [8, 15]
    assert kf.rejections["nonfinite"] == kf.rejections["gated"] == 0


@pytest.mark.parametrize("start", ["stationary", "inflated"])
def test_the_gate_opens_on_the_sample_after_reinit_after_samples(start):
    """``REINIT_AFTER`` = 8: after a reset, a 20-sigma outlier is let in as the 8th sample and gated (the whole
    frame) as the 9th; from the stationary covariance (the fast path from the 9th sample on) and from an
    inflated one (the full recursion throughout)."""
    from estimation.augmented_kf import REINIT_AFTER

    assert REINIT_AFTER == 8
    rng = np.random.default_rng(6)
    model, Q, R = random_augmented(rng)
    for k, gated in ((8, 0), (9, 4)):
        kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[np.inf] * 4)
        outlier = np.array([0.0, 0.0, 20.0 * np.sqrt(kf.innovation_covariance[2, 2]), 0.0])  # 20 sigma, in range
        if start == "inflated":
            kf.reset(None, 3.0 * kf.steady_state_prior_covariance)
        for _ in range(k - 1):
            kf.update(np.zeros(4))
            kf.predict(0.0)
        before = kf.x
        kf.update(outlier)
        assert kf.rejections["gated"] == gated, (start, k)
        assert (np.array_equal(kf.x, before) if gated else not np.allclose(kf.x, before)), (start, k)


def _kf(**given):
    i2 = np.eye(2)
    return AugmentedKalmanFilter(np.eye(2) * 0.9, np.ones((2, 1)), np.eye(2), i2 * 1e-3, i2 * 1e-2, **given)


@pytest.mark.parametrize("call, error, message", [
    (lambda: _kf(gate=0.0), ValueError, r"gate must be a positive chi-square threshold, got 0.0"),
    (lambda: _kf(gate=True), ValueError, r"gate must be a positive chi-square threshold, got True"),
    (lambda: _kf(reinit_after=0), ValueError, r"reinit_after must be an integer >= 1 \(samples\), got 0"),
    (lambda: _kf(reinit_after=2.0), ValueError, r"reinit_after must be an integer >= 1"),
    (lambda: _kf(initial_state=np.zeros(2)), TypeError, r"initial_state must be callable"),
    (lambda: AugmentedKalmanFilter(np.eye(2), np.ones((2, 1)), np.eye(2), np.array([[1.0, 0.1], [0.0, 1.0]]),
                                   np.eye(2)), ValueError, r"Q must be symmetric"),
    (lambda: ShapingFilterEstimator(random_walk=-1e-9), ValueError, r"random_walk must be a finite number >= 0"),
])
def test_the_filters_refuse_a_bad_argument_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", [lambda: _kf(reinit_after=1), lambda: ShapingFilterEstimator(random_walk=0.0)])
def test_the_filters_accept_the_values_on_their_documented_boundaries(call):
    call()


def test_the_average_estimate_is_over_the_last_10_by_default():
    """``theta_average()`` is the mean of the last 10 estimates (the slides' "Av last 10 est"), worked by hand
    over a history of 30 that moves, and all of them when there are fewer."""
    est = ShapingFilterEstimator()
    rng = np.random.default_rng(8)
    phi = np.cumsum(rng.normal(scale=0.01, size=32))
    p = np.diff(np.concatenate([[0.0], phi])) / 0.25
    for a, b in zip(p, phi, strict=True):
        est.update(p=a, phi=b)
    history = np.array(est.history)
    assert len(history) >= 25 and np.ptp(history[-10:], axis=0).max() > 0
    np.testing.assert_allclose(est.theta_average(), history[-10:].mean(axis=0), rtol=1e-12)
    assert not np.allclose(est.theta_average(), history[-5:].mean(axis=0), rtol=1e-6)
    np.testing.assert_allclose(est.theta_average(100), history.mean(axis=0), rtol=1e-12)


def test_clean_stationary_frames_take_the_fast_path_and_a_fault_the_full_screening():
    """Once stationary with its gate open, every clean frame is updated by the one-product fast path (the full
    screening ``_screen`` is not called: 60 frames, 0 calls), with the estimate of filterpy's steady-state update;
    a frame with an out-of-range channel goes through the screening, and so does the frame after a missing one."""
    rng = np.random.default_rng(6)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    for _ in range(20):
        kf.update(rng.normal(scale=0.01, size=4))
        kf.predict(0.0)
    assert kf.stationary
    calls = []
    screen = kf._screen
    kf._screen = lambda y, count=True: calls.append(1) or screen(y, count)
    for _ in range(60):
        y = rng.normal(scale=0.01, size=4)
        x_ss = kf._AB @ np.append(kf._kf.x[:, 0], 0.0) if kf._u_pending is not None else kf._kf.x[:, 0]
        kf.update(y)
        np.testing.assert_allclose(kf._kf.x[:, 0], x_ss + kf._K_ss @ (y - model.C @ x_ss), rtol=1e-10, atol=1e-14)
        kf.predict(0.0)
    assert calls == []
    kf.update(np.array([0.0, 0.0, 3.0, 0.0]))
    assert calls == [1]
    kf.predict(0.0)
    kf.update(None)
    kf.predict(0.0)
    kf.update(rng.normal(scale=0.01, size=4))
    assert calls == [1, 1]


def test_a_reading_at_its_limit_is_in_range_and_one_beyond_is_not():
    """The range screening accepts ``|y_i| <= limits_i`` (its docstring's "in range"): right after a reset (the
    full screening, not the fast path) a channel exactly at its limit of 1 is used, one a hair beyond it is
    counted out of range, on either sign."""
    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, limits=[1.0, 1.0, 1.0, 1.0])
    for k, (value, out) in enumerate(((1.0, 0), (-1.0, 0), (np.nextafter(1.0, 2.0), 1), (-1.0 - 1e-12, 1))):
        kf.reset()
        y = np.zeros(4)
        y[k % 4] = value
        kf.update(y)
        assert kf.rejections["out_of_range"] == out and bool(kf.last_rejected[k % 4]) == bool(out), value
        assert kf.partial_updates == out
