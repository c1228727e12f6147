"""The k-step forecasts along a record (estimation.forecast): the model recursion worked by hand, the caller's
filtered states left as they were, the roll forecast error of a record the model made itself."""

import numpy as np
import pytest
from test_estimation import random_augmented

from estimation import AugmentedKalmanFilter, ar_companion
from estimation.forecast import kstep_forecasts
from plant import NavalVessel, Rudder
from rhc import AugmentedModel

A_TRUE = np.array([1.70, -0.80])  # poles 0.894 exp(+-0.315 j): 1.26 rad/s at Ts = 0.25 s


def test_forecast_through_the_load_model_is_the_model_recursion():
    model = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(A_TRUE))
    rng = np.random.default_rng(1)
    X, u = rng.normal(size=(30, model.n)), rng.normal(size=30) * 0.1
    F = kstep_forecasts(model.A, model.B, X, u, 5)
    x = X[3]
    for j in range(5):
        x = model.A @ x + model.B[:, 0] * u[3 + j]
        np.testing.assert_allclose(F[3, j], x, rtol=1e-12, atol=1e-14)
    kept = X.copy()
    Z = kstep_forecasts(model.A, model.B, X, u, 1, model.disturbance_slice)
    np.testing.assert_array_equal(X, kept)  # the caller's filtered states are left as they were
    x0 = X[0].copy()
    x0[model.disturbance_slice] = 0.0
    np.testing.assert_allclose(Z[0, 0], model.A @ x0 + model.B[:, 0] * u[0], rtol=1e-12, atol=1e-14)


def test_the_forecast_helpers_refuse_records_that_do_not_fit():
    """``kstep_forecasts`` needs at least one sample more than its steps (steps + 1 samples give one forecast,
    worked here by hand: A x + B u applied twice); ``filtered_states`` a 2-D y of one row per input."""
    from estimation import AugmentedKalmanFilter
    from estimation.forecast import filtered_states

    A, B = np.array([[0.5, 0.0], [0.0, 0.25]]), np.array([1.0, 2.0])
    X, u = np.array([[1.0, 1.0], [0.0, 0.0], [9.0, 9.0]]), np.array([1.0, -1.0, 0.0])
    out = kstep_forecasts(A, B, X, u, 2)
    assert out.shape == (1, 2, 2)
    first = A @ X[0] + B * u[0]
    np.testing.assert_allclose(out[0], [first, A @ first + B * u[1]])
    with pytest.raises(ValueError, match="record of 3 samples too short for 3 steps"):
        kstep_forecasts(A, B, X, u, 3)
    kf = AugmentedKalmanFilter(np.eye(2), np.ones(2), np.eye(2), np.eye(2), np.eye(2))
    with pytest.raises(ValueError, match=r"y must be \(n, p\) and u \(n,\)"):
        filtered_states(kf, np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r"y must be \(n, p\) and u \(n,\)"):
        filtered_states(kf, np.zeros((3, 2)), np.zeros(4))


def test_the_roll_forecast_error_of_a_record_the_model_made_itself_is_zero():
    """A noiseless record of ``x+ = A x + B u``, ``y = C x``, the filter started on the true state: every
    innovation is zero, every forecast ``C_phi x_{k+j|k}`` the measured ``phi_{k+j}``, the error 0 (and the
    same record one sample shifted is not)."""
    from estimation.forecast import roll_forecast_error

    rng = np.random.default_rng(4)
    model, Q, R = random_augmented(rng)
    x = rng.normal(scale=0.1, size=7)
    x0 = x.copy()
    u = rng.normal(scale=0.05, size=300)
    y = np.empty((300, 4))
    for k in range(300):
        y[k] = model.C @ x
        x = model.A @ x + model.B[:, 0] * u[k]
    kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, R, x0=x0, gate=np.inf)
    assert roll_forecast_error(kf, model.A, model.B, model.C, y, u, 12) < 1e-24
    kf.reset(x0)
    shifted = np.vstack([y[:1], y[:-1]])
    assert roll_forecast_error(kf, model.A, model.B, model.C, shifted, u, 12) > 1e-8
