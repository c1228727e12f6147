"""Wave preview: the QP's disturbance term, the fusion, fault handling, and the sensors' stated quality."""

import math

import numpy as np
import pytest
from conftest import AR_BEAM, forecast_correlation

from estimation import ar_companion
from plant import NavalVessel, Rudder
from plant.sensors.preview import Preview
from plant.sensors.preview_sensors import ExactPreview, PreviewFaults, SurrogatePreview
from rhc import AugmentedModel, RHCController
from rhc.qp import condense, disturbance_gain


def test_disturbance_gain_is_the_gradient_of_the_simulated_cost():
    """``H U + F x0 + F_w w`` is the gradient of the cost (13) summed along an explicit simulation."""
    rng = np.random.default_rng(3)
    n, m, p, N = 5, 1, 3, 6
    A = rng.normal(size=(n, n)) * 0.3 + np.eye(n) * 0.5
    B, E = rng.normal(size=(n, m)), rng.normal(size=(n, p))
    Qbar = np.diag(rng.uniform(0.5, 2, n))
    P = np.diag(rng.uniform(0.5, 2, n))
    Rbar = np.array([[0.7]])
    Tbar = rng.normal(size=(m, n)) * 0.1
    x0, w = rng.normal(size=n), rng.normal(size=(N, p))

    def cost(U):
        x, J = x0.copy(), 0.0
        for j in range(N):
            J += 0.5 * Rbar[0, 0] * U[j] ** 2 + U[j] * (Tbar @ x)[0]
            x = A @ x + B[:, 0] * U[j] + E @ w[j]
            J += 0.5 * x @ (P if j == N - 1 else Qbar) @ x
        return J

    H, F = condense(A, B, Qbar, Rbar, Tbar, P, N)
    F_w = disturbance_gain(A, B, E, Qbar, Tbar, P, N)
    U = rng.normal(size=N)
    h = 1e-4
    grad = np.array([(cost(U + h * e) - cost(U - h * e)) / (2 * h) for e in np.eye(N)])
    np.testing.assert_allclose(H @ U + F @ x0 + F_w @ w.ravel(), grad, rtol=1e-7, atol=1e-9)


@pytest.fixture(scope="module")
def load_model():
    return AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))


def _preview(lead, roll, **kw):
    return Preview(np.asarray(lead, float), np.asarray(roll, float), **kw)


def _twins(load_model, noise, N=20):
    a = RHCController(load_model, *noise, horizon=N, solver="daqp")
    b = RHCController(load_model, *noise, horizon=N, solver="daqp")
    return a, b


def test_preview_of_the_filters_own_forecast_changes_nothing(load_model, noise):
    """A preview equal to the AR forecast (w = 0) gives the command without preview, and a different one
    moves it (steps without a measurement, so the filter's state is known before the step)."""
    a, b = _twins(load_model, noise)
    y = np.array([0.002, 0.0001, 0.005, 0.001])
    a.step(y)
    b.step(y)
    fusion = b._fusion
    x = b.kalman.x.copy()
    ar = fusion.ar_rows @ x
    same = _preview(fusion.lead, ar, age=0.0, latency=0.0, update_period=0.25)
    u_a, u_b = a.step(None), b.step(None, preview=same)
    assert b.last_preview_used and b.preview_steps == 1
    assert abs(u_a) < 0.5 * a.u_max and abs(u_a - a.u_prev) < a.du_max  # an interior plan, free to move
    assert abs(u_a - u_b) < 1e-9
    other = _preview(fusion.lead, ar + 0.002, age=0.0, latency=0.0, update_period=0.25)
    assert abs(a.step(None) - b.step(None, preview=other)) > 1e-4


@pytest.mark.parametrize("bad, kind", [
    (dict(age=5.0, latency=1.0, update_period=2.5), "preview_late"),
    (dict(roll=np.full(40, np.nan)), "preview_nonfinite"),
    (dict(roll=np.full(40, 3.0)), "preview_absurd"),
    (dict(roll=np.zeros(39)), "preview_malformed"),
    (dict(lead=np.zeros(40)), "preview_malformed"),
    (dict(lead=np.r_[0.0, 2.0, 1.0, np.linspace(3, 10, 37)]), "preview_malformed"),  # all after the first
    (dict(roll=np.zeros((40, 2))), "preview_malformed"),
    (dict(lead=np.tile(np.linspace(0, 10, 40)[:, None], 2), roll=np.zeros((40, 2))), "preview_malformed"),
    (dict(roll_variance=-np.ones(40)), "preview_absurd"),
])
def test_a_bad_preview_is_ignored_and_counted(load_model, noise, bad, kind):
    a, b = _twins(load_model, noise)
    y = np.array([0.02, 0.001, 0.05, 0.01])
    good = dict(lead=np.linspace(0, 10, 40), roll=np.full(40, 0.01), age=1.0, latency=1.0, update_period=2.5)
    preview = Preview(**{**good, **bad})
    assert a.step(y) == b.step(y, preview=preview)
    assert b.fault_counts[kind] == 1 and not b.last_preview_used
    assert sum(b.fault_counts.values()) == 1


def test_not_a_preview_is_counted_and_a_model_without_load_columns_refuses(load_model, noise):
    ctrl = RHCController(load_model, *noise, horizon=10)
    ctrl.step(np.zeros(4), preview="waves")
    assert ctrl.fault_counts["preview_malformed"] == 1
    bare = AugmentedModel(load_model.A, load_model.B, load_model.C, load_model.Ts, load_model.states, "load")
    with pytest.raises(ValueError, match="takes no preview"):
        RHCController(bare, *noise, horizon=10).step(np.zeros(4), preview=_preview([0, 1], [0, 0]))


def test_bounds_hold_whatever_the_preview(load_model, noise):
    ctrl = RHCController(load_model, *noise, horizon=30)
    rng = np.random.default_rng(0)
    u_prev = 0.0
    for _ in range(150):
        p = _preview(np.linspace(0, 12, 49), rng.normal(0, 0.3, 49), yaw=rng.normal(0, 0.3, 49),
                     age=0.0, latency=0.0, update_period=0.25)
        u = ctrl.step(rng.normal(0, 0.05, 4), preview=p)
        assert abs(u) <= ctrl.u_max and abs(u - u_prev) <= ctrl.du_max
        u_prev = u


@pytest.mark.parametrize("rho", [0.93, 0.7])
def test_surrogate_has_its_stated_correlation_and_error_variance(sea_a, rho):
    """corr(M^, M) = rho and E[(M - M^)^2] = (1 - rho^2) var M (the construction's algebra), over 600 s."""
    real, loads, vessel = sea_a
    s = SurrogatePreview(loads, vessel.restoring, rho, seed=1)
    leads = np.array([1.0, 5.0, 10.0])
    corr = forecast_correlation(s, loads, vessel.restoring, leads, np.arange(100.0, 700.0, 0.5))
    np.testing.assert_allclose(corr, rho, atol=0.03)
    var = 0.5 * np.sum(np.abs(loads.gain[1] / vessel.restoring * real.amplitude) ** 2)
    np.testing.assert_allclose(s.preview(300.0).roll_variance, (1 - rho**2) * var)


def test_surrogate_forecasts_are_consistent_and_arrive_late(sea_a):
    _, loads, vessel = sea_a
    s = SurrogatePreview(loads, vessel.restoring, 0.85, seed=2)
    assert s.preview(100.5).age == pytest.approx(3.0)  # still the forecast observed at 97.5 s
    p = s.preview(101.0)
    assert p.age == pytest.approx(1.0) and p.latency == 1.0 and p.update_period == 2.5
    q = s.preview(103.5)  # the next forecast, 2.5 s later: the same sea 2.5 s on, nearly the same forecast
    common = np.linspace(0, 10, 21)
    a, b = np.interp(common + 2.5, p.lead, p.roll), np.interp(common, q.lead, q.roll)
    assert np.corrcoef(a, b)[0, 1] > 0.97


def test_exact_preview_is_the_true_load(sea_a):
    _, loads, vessel = sea_a
    p = ExactPreview(loads, vessel.restoring).preview(250.0)
    np.testing.assert_allclose(p.roll, np.asarray(loads.forces(250.0 + p.lead))[1] / vessel.restoring,
                               rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("t", [250.0, 251.3, 252.41])
def test_a_preview_reaches_back_to_the_present_by_at_most_one_resolution_step(sea_a, t):
    """Between updates the forecast ages, and its leads relative to ``t`` slide back: the preview keeps those from
    one resolution step behind the present on, so that it always covers lead 0 (the QP reads the load now, by
    interpolation), and it drops those further behind."""
    _, loads, vessel = sea_a
    sensor = ExactPreview(loads, vessel.restoring, update_period=2.5)
    p = sensor.preview(t)
    lead = np.asarray(p.lead)
    assert -sensor.resolution <= lead[0] <= 0.0 and np.all(np.diff(lead) > 0)
    all_leads = np.asarray(sensor._offsets) - p.age
    np.testing.assert_allclose(lead, all_leads[all_leads >= -sensor.resolution], rtol=0, atol=1e-12)


def test_preview_faults_schedule(sea_a):
    _, loads, vessel = sea_a
    s = PreviewFaults(ExactPreview(loads, vessel.restoring), [("lost", 10, 20), ("late", 20, 30),
                                                              ("nonfinite", 30, 40), ("shape", 40, 50)])
    assert s.preview(15.0) is None
    late = s.preview(25.0)
    assert late.age > late.latency + late.update_period
    # A late preview is the forecast issued latency + 2 update periods earlier, as it was: the same loads at the
    # same instants, so each lead is shorter by that time and the age longer by it.
    inner = ExactPreview(loads, vessel.restoring)
    shift = inner.latency + 2 * inner.update_period
    stale = inner.preview(25.0 - shift)
    assert shift > 0 and late.age == pytest.approx(stale.age + shift, abs=1e-12)
    np.testing.assert_allclose(late.lead, stale.lead - shift, rtol=0, atol=1e-12)
    np.testing.assert_allclose(late.roll, stale.roll, rtol=1e-9, atol=1e-15)
    assert np.all(np.isnan(s.preview(35.0).roll))
    p = s.preview(45.0)
    assert p.roll.size == p.lead.size - 1
    assert s.preview(55.0).age == 0.0
    with pytest.raises(ValueError, match="fault kind"):
        PreviewFaults(s, [("melted", 0, 1)])


def test_calibration_measures_the_models_own_forecast_error_on_the_models_own_record(load_model, noise):
    """On a record the model itself generates (its process and measurement noise, random commands), the
    measured relative forecast error r_j matches the model's (its steady-state covariance propagated by
    S_{j+1} = A S_j A' + W over the stationary variance) to within sampling error."""
    Q, R = noise
    ctrl = RHCController(load_model, Q, R, horizon=12, solver="daqp")
    model_r = ctrl._fusion.relative_ar_variance.copy()
    rng = np.random.default_rng(11)
    n_samples = 40000
    A, B, C = load_model.A, load_model.B.ravel(), load_model.C
    x = np.zeros(load_model.n)
    y, u, d = np.empty((n_samples, 4)), rng.normal(0, 0.02, n_samples), np.empty(n_samples)
    w = rng.multivariate_normal(np.zeros(load_model.n), Q, n_samples)
    v = rng.multivariate_normal(np.zeros(4), R, n_samples)
    for k in range(n_samples):
        y[k], d[k] = C @ x + v[k], x[load_model.index("d_0")]
        x = A @ x + B * u[k] + w[k]
    r = ctrl.calibrate_preview(y, u, d)
    assert ctrl.preview_calibrated and r.shape == (12,)
    np.testing.assert_allclose(r, model_r, rtol=0.05)
    assert np.all(np.diff(r) >= 0) and r.max() <= 1.0


def test_calibration_refuses_a_short_or_ragged_record(load_model, noise):
    ctrl = RHCController(load_model, *noise, horizon=12)
    with pytest.raises(ValueError, match="too short"):
        ctrl.calibrate_preview(np.zeros((40, 4)), np.zeros(40), np.zeros(40))
    with pytest.raises(ValueError, match="u"):
        ctrl.calibrate_preview(np.zeros((100, 4)), np.zeros(99), np.zeros(100))
    with pytest.raises(ValueError, match="load"):
        ctrl.calibrate_preview(np.zeros((100, 4)), np.zeros(100), np.zeros(90))
    for y in (np.zeros(400), np.zeros((100, 3)), np.zeros((100, 4, 1))):  # not one (n, 4) record
        with pytest.raises(ValueError, match=r"y must be \(n_samples, 4\)"):
            ctrl.calibrate_preview(y, np.zeros(100), np.zeros(100))


def _fusion(load_model, noise, N=12):
    ctrl = RHCController(load_model, *noise, horizon=N, solver="daqp")
    ctrl.step(np.array([0.002, 0.0001, 0.005, 0.001]))
    return ctrl, ctrl._fusion, ctrl.kalman.x.copy()


def test_an_exact_preview_on_its_own_grid_is_read_at_the_middle_of_each_sample(load_model, noise):
    """An exact preview of the straight line ``p(t) = 0.01 + 0.002 t`` given at 0.1 s leads (not the fusion's
    grid; linear interpolation is exact on a line): ``w_j = p((j + 1/2) Ts) - e_d' A^j x0``, with ``e_d' A^j``
    from numpy's matrix powers."""
    ctrl, fusion, x0 = _fusion(load_model, noise)
    lead = np.arange(0.0, 5.0, 0.1)
    kind, w = fusion.fuse(_preview(lead, 0.01 + 0.002 * lead, age=0.0, latency=0.0, update_period=0.25), x0)
    e = load_model.states.index("d_0")
    ar = np.array([np.linalg.matrix_power(load_model.A, j)[e] @ x0 for j in range(12)])
    want = 0.01 + 0.002 * (np.arange(12) + 0.5) * load_model.Ts - ar
    assert kind is None
    np.testing.assert_allclose(w, want, rtol=1e-12, atol=1e-15)
    short = _preview([0.0, 1.0], [0.01, 0.012], age=0.0, latency=0.0, update_period=0.25)
    w_short = fusion.fuse(short, x0)[1]
    inside = (np.arange(12) + 0.5) * load_model.Ts <= 1.0  # 0.125..0.875 s: 4 samples; beyond it no preview
    assert inside.sum() == 4 and np.all(w_short[~inside] == 0.0) and np.all(w_short[inside] != 0.0)


@pytest.mark.parametrize("age, late", [(1.0, False), (2.2, False), (3.5, False), (3.5 + 2e-6, True), (5.0, True)])
def test_a_preview_is_late_only_past_its_latency_and_one_update_period(load_model, noise, age, late):
    """Latency 1 s, a forecast every 2.5 s: the newest one is up to 3.5 s old in normal service (the next is
    due then), so only an older one is late (``AGE_TOLERANCE`` = 1e-6 s of clock quantisation)."""
    _, fusion, x0 = _fusion(load_model, noise)
    kind, _ = fusion.fuse(_preview(np.linspace(0, 10, 41), np.full(41, 0.01), age=age, latency=1.0,
                                   update_period=2.5), x0)
    assert kind == ("preview_late" if late else None)


def test_a_preview_with_its_variance_is_fused_by_minimum_variance(load_model, noise):
    """Where the AR forecast knows nothing (``r_j = 1``) the fused load is the preview itself, ``G_j = c_j``
    and ``w_j = p_j - c_j d^AR_j``; where it is exact (``r_j = 0``) the preview is ignored; in between
    ``G = r s^2 / (r s^2 + v / c)``. ``s^2`` is the preview's own ``mean(p^2) + mean(v)`` over its leads and
    ``c = 1 - v / s^2``, here by hand."""
    _, fusion, x0 = _fusion(load_model, noise)
    lead = fusion.lead.copy()
    p, v = 0.01 + 0.004 * np.sin(lead), np.full(lead.size, 2e-5)
    preview = _preview(lead, p, roll_variance=v, age=0.0, latency=0.0, update_period=0.25)
    ar = fusion.ar_rows @ x0
    s2 = (p @ p + v.sum()) / p.size
    c = 1 - v / s2
    for r in (1.0, 0.0, 0.3):
        fusion.relative_ar_variance = np.full(lead.size, r)
        G = r * s2 / (r * s2 + v / c)
        np.testing.assert_allclose(fusion.fuse(preview, x0)[1], G * (p / c - ar), rtol=1e-12, atol=1e-16)
    fusion.relative_ar_variance = np.ones(lead.size)
    np.testing.assert_allclose(fusion.fuse(preview, x0)[1], p - c * ar, rtol=1e-12)


def test_a_preview_noisier_than_its_load_is_shrunk_no_further_than_five_percent(load_model, noise):
    """Where a lead's variance ``v`` is near or above the load's ``s^2`` the shrinkage ``c = 1 - v / s^2`` is held
    at the documented floor of 0.05 (a forecast knowing 5 % of the load's variance), so ``w = G (p / c - d^AR)``
    with ``G = r s^2 / (r s^2 + v / c)``, here by hand."""
    _, fusion, x0 = _fusion(load_model, noise)
    lead = fusion.lead.copy()
    p = 0.01 + 0.004 * np.sin(lead)
    v = np.full(lead.size, 2e-5)
    v[[2, 5, 9]] = 3e-4  # beyond s^2: 1 - v / s^2 < 0 there
    preview = _preview(lead, p, roll_variance=v, age=0.0, latency=0.0, update_period=0.25)
    ar = fusion.ar_rows @ x0
    s2 = (p @ p + v.sum()) / p.size
    assert np.all((1 - v / s2 < 0.05) == (v > 1e-4))
    c = np.where(v > 1e-4, 0.05, 1 - v / s2)
    fusion.relative_ar_variance = np.full(lead.size, 0.4)
    G = 0.4 * s2 / (0.4 * s2 + v / c)
    np.testing.assert_allclose(fusion.fuse(preview, x0)[1], G * (p / c - ar), rtol=1e-12, atol=1e-16)


def test_reset_forgets_the_preview_count(load_model, noise):
    ctrl = RHCController(load_model, *noise, horizon=10)
    exact = _preview(np.linspace(0, 5, 21), np.full(21, 0.01), age=0.0, latency=0.0, update_period=0.25)
    for _ in range(3):
        ctrl.step(np.zeros(4), preview=exact)
    assert ctrl.preview_steps == 3
    ctrl.reset()
    assert ctrl.preview_steps == 0
    ctrl.step(np.zeros(4), preview=exact)
    assert ctrl.preview_steps == 1


def test_calibration_refuses_a_record_too_short_or_of_the_wrong_shape(load_model, noise):
    """At least 4 N samples to measure N leads; X has one column per state."""
    _, fusion, _ = _fusion(load_model, noise)
    n = load_model.n
    with pytest.raises(ValueError, match=r"a record of 47 samples is too short to measure 12 leads \(at least 48\)"):
        fusion.calibrate(np.zeros((47, n)), np.zeros(47))
    with pytest.raises(ValueError, match=rf"X must be \(n_samples, {n}\) and load \(n_samples,\), got \(60, 3\)"):
        fusion.calibrate(np.zeros((60, 3)), np.zeros(60))
    with pytest.raises(ValueError, match="X and load must be finite"):
        fusion.calibrate(np.full((60, n), np.nan), np.zeros(60))


def test_calibration_is_the_running_largest_forecast_error_over_the_loads_mean_square(load_model, noise):
    """``r_j`` by hand on a short random record: the mean square of ``d_{k+j} - e_d' A^j x_k`` (numpy's matrix
    powers) over ``k < n - N``, over the record's mean square, made non-decreasing in ``j`` (the running largest:
    a longer lead never forecasts better) and clipped to 1; the record is one whose raw ratio dips with lead."""
    _, fusion, _ = _fusion(load_model, noise)
    rng = np.random.default_rng(5)
    n, N = 60, 12
    m = n - N
    X, d = rng.normal(size=(n, load_model.n)) * 0.001, rng.normal(size=n) * 0.01
    d[m:] *= 2  # the record's end louder: the leads' windows below its mean square
    e = load_model.states.index("d_0")
    raw = np.array([np.mean([(d[k + j] - np.linalg.matrix_power(load_model.A, j)[e] @ X[k]) ** 2
                             for k in range(m)]) for j in range(N)]) / np.mean(d * d)
    assert np.any(np.diff(raw) < 0) and raw[0] < 1
    want = np.minimum([raw[:j + 1].max() for j in range(N)], 1.0)
    np.testing.assert_allclose(fusion.calibrate(X, d), want, rtol=1e-12)
    np.testing.assert_allclose(fusion.relative_ar_variance, want, rtol=1e-12)


def test_the_exact_preview_is_the_loads_at_its_leads_on_and_off_the_grid(sea_a):
    """ExactPreview's roll and yaw at each lead are ``forces(t + lead) / restoring`` (to rounding), whether its
    observation times fall on the 0.25 s lead grid (block path) or between (0.1 s forecasts), across a block's
    end (200 s of loads per block); a span of 2.125 s gives the 18 leads 0, 0.125, .., 2.125 (the documented
    0.125 s resolution)."""
    from plant.sensors.preview_sensors import ExactPreview

    _, loads, vessel = sea_a
    for period in (0.25, 0.1):
        sensor = ExactPreview(loads, vessel.restoring, update_period=period)
        for t in (0.3, 12.7, 199.9, 201.3):
            p = sensor.preview(t)
            _, K, N = np.asarray(loads.forces(t + p.lead)) / vessel.restoring
            np.testing.assert_allclose(p.roll, K, rtol=1e-9, atol=1e-12 * np.abs(K).max())
            np.testing.assert_allclose(p.yaw, N, rtol=1e-9, atol=1e-12 * np.abs(N).max())
    short = ExactPreview(loads, vessel.restoring, span=2.125).preview(0.0)
    np.testing.assert_allclose(short.lead, 0.125 * np.arange(18), atol=1e-12)


def test_the_surrogates_biases_and_current_are_what_they_say(sea_a):
    """At correlation 1 the surrogate is the exact preview apart from its stated errors: a phase error of pi and
    a gain error of 0.1 give -1.1 times the exact loads; an unknown current U_c advances each component's phase
    by k U_c per second of lead, with the deep-water wavenumber k = w^2 / g - summed here directly in numpy."""
    from plant.sensors.preview_sensors import ExactPreview

    real, loads, vessel = sea_a
    t = 40.0
    exact = ExactPreview(loads, vessel.restoring, update_period=2.5, latency=1.0).preview(t)
    biased = SurrogatePreview(loads, vessel.restoring, 1.0, seed=0, gain_error=0.1, phase_error=math.pi).preview(t)
    np.testing.assert_allclose(biased.lead, exact.lead)
    np.testing.assert_allclose(biased.roll, -1.1 * exact.roll, rtol=1e-9, atol=1e-12 * np.abs(exact.roll).max())
    np.testing.assert_allclose(biased.yaw, -1.1 * exact.yaw, rtol=1e-9, atol=1e-12 * np.abs(exact.yaw).max())
    current = 0.8
    p = SurrogatePreview(loads, vessel.restoring, 1.0, seed=0, current=current).preview(t)
    t_obs = 37.5  # the newest forecast at 40 s: observed at 37.5 s, available 1 s later
    lead_obs = t + p.lead - t_obs
    k = real.omega**2 / 9.81  # plant.units.G
    gain = np.asarray(loads.gain)[1] / vessel.restoring
    phase = np.outer(t + p.lead, real.omega_e) + np.outer(lead_obs, k * current)
    want = np.real(np.exp(1j * phase) @ (gain * real.complex_amplitude))
    np.testing.assert_allclose(p.roll, want, rtol=1e-8, atol=1e-10 * np.abs(want).max())


def test_the_surrogates_current_runs_each_component_by_its_wavenumber_in_a_quartering_sea():
    """Case B (quartering, 45 deg): the encounter frequency is not the wave's, and the current's phase advance
    per second of lead is still ``k U_c`` with ``k = w^2 / g`` of the absolute frequency ``w`` (the wave's length
    is set by ``w``), the components met at ``w_e`` - summed directly in numpy."""
    from plant import NavalVessel, Rudder, WaveLoads, WaveRealisation, scenario

    sc = scenario("B")
    real = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(7))
    assert np.abs(real.omega_e - real.omega).max() > 0.3
    vessel = NavalVessel()
    loads = WaveLoads.for_vessel(vessel, Rudder(), real)
    t, t_obs, current = 40.0, 37.5, -0.6
    p = SurrogatePreview(loads, vessel.restoring, 1.0, seed=0, current=current).preview(t)
    k = real.omega**2 / 9.81
    gain = np.asarray(loads.gain)[1] / vessel.restoring
    phase = np.outer(t + p.lead, real.omega_e) + np.outer(t + p.lead - t_obs, k * current)
    want = np.real(np.exp(1j * phase) @ (gain * real.complex_amplitude))
    np.testing.assert_allclose(p.roll, want, rtol=1e-8, atol=1e-10 * np.abs(want).max())


def test_a_preview_is_frozen_and_its_documented_defaults_are_a_fresh_forecast_each_period():
    """``Preview(lead, roll)``: no yaw and no error variances, age 0, latency 0 and a forecast every 0.25 s (its
    docstring); a preview cannot be changed once made."""
    import dataclasses

    p = Preview(np.array([0.0, 1.0]), np.array([0.1, 0.2]))
    assert (p.yaw, p.roll_variance, p.yaw_variance) == (None, None, None)
    assert (p.age, p.latency, p.update_period) == (0.0, 0.0, 0.25)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.age = 1.0
