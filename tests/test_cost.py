"""The cost of the slides [DeDona2004] (rhc.cost): the stage weights of eqs. (10)-(13) against the output cost
they rewrite, the terminal weight and the LQR gain against the Riccati equation solved here by iteration, and
the output weights of eq. (11) with their documented defaults and refusals."""

import dataclasses

import numpy as np
import pytest
from test_qp import random_system

from rhc import RHCWeights, lqr_gain, stage_weights, terminal_weight


@pytest.mark.parametrize("seed, m", [(0, 1), (1, 1), (2, 2)])
def test_the_terminal_weight_and_the_lqr_gain_solve_the_riccati_equation_with_its_cross_term(seed, m):
    """For the stage cost ``x'Qbar x + u'Rbar u + 2 u'Tbar x``, iterating the Riccati recursion
    ``P <- A'PA + Qbar - (A'PB + Tbar')(Rbar + B'PB)^-1 (B'PA + Tbar)`` to its fixed point gives
    ``terminal_weight``, and its gain ``(Rbar + B'PB)^-1 (B'PA + Tbar)`` is ``lqr_gain``: the cost of ``u = -K x``
    simulated over a long run from a random state equals ``x0' P x0``."""
    rng = np.random.default_rng(seed)
    A, B, C, Q, S, R = random_system(rng, m=m)
    Qbar, Rbar, Tbar = stage_weights(A, B, C, Q, S, R)
    P = np.zeros_like(A)
    for _ in range(5000):
        G = np.linalg.solve(Rbar + B.T @ P @ B, B.T @ P @ A + Tbar)
        P = A.T @ P @ A + Qbar - (A.T @ P @ B + Tbar.T) @ G
    np.testing.assert_allclose(terminal_weight(A, B, Qbar, Rbar, Tbar), P, rtol=1e-9, atol=1e-12)
    K = lqr_gain(A, B, Rbar, Tbar, P)
    np.testing.assert_allclose(K, np.linalg.solve(Rbar + B.T @ P @ B, B.T @ P @ A + Tbar), rtol=1e-12)
    x0 = rng.normal(size=A.shape[0])
    x, cost = x0.copy(), 0.0
    for _ in range(3000):
        u = -K @ x
        cost += x @ Qbar @ x + u @ Rbar @ u + 2 * u @ Tbar @ x
        x = A @ x + B @ u
    assert cost == pytest.approx(x0 @ P @ x0, rel=1e-8)
    assert np.abs(Tbar).max() > 0.1 * np.abs(Qbar).max()  # the cross term is not negligible here


def test_stage_weights_reproduce_the_output_cost():
    rng = np.random.default_rng(42)
    A, B, C, Q, S, R = random_system(rng)
    Qbar, Rbar, Tbar = stage_weights(A, B, C, Q, S, R)
    for _ in range(5):
        x, u = rng.normal(size=5), rng.normal(size=1)
        y, y_next = C @ x, C @ (A @ x + B @ u)
        direct = y @ Q @ y + (y_next - y) @ S @ (y_next - y) + u @ R @ u
        assert x @ Qbar @ x + u @ Rbar @ u + 2 * u @ Tbar @ x == pytest.approx(direct, rel=1e-12)


def test_rhc_weights_defaults_are_the_tuned_ones_and_fill_equation_11():
    """The defaults tuned in beam seas (``benchmarks/tune_weights.py``, case A) and the output weights of the
    slides' equation (11), written out by hand: ``Q = diag(Qp, 0, Qphi, Qpsi)``, ``S = diag(Sp, 0, 0, 0)``."""
    w = RHCWeights()
    assert (w.Qp, w.Qphi, w.Qpsi, w.Sp, w.R) == (0.3, 10.0, 0.02, 20.0, 0.01)
    w = RHCWeights(Qp=1.0, Qphi=2.0, Qpsi=3.0, Sp=4.0, R=5.0)
    np.testing.assert_array_equal(w.Q, [[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 2, 0], [0, 0, 0, 3]])
    np.testing.assert_array_equal(w.S, [[4, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])


def test_rhc_weights_are_frozen_and_refuse_negative_or_zero_input_weight():
    with pytest.raises(dataclasses.FrozenInstanceError):
        RHCWeights().R = 1.0
    RHCWeights(Qp=0.0, Qphi=0.0, Qpsi=0.0, Sp=0.0)  # output weights may be zero
    for name in ("Qp", "Qphi", "Qpsi", "Sp"):
        with pytest.raises(ValueError, match=f"RHCWeights.{name} must be >= 0"):
            RHCWeights(**{name: -1e-9})
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="RHCWeights.R must be > 0"):
            RHCWeights(R=bad)


def test_stage_weights_refuse_wrong_shapes_and_an_input_weight_not_positive_definite():
    """The refusals of ``stage_weights``, each with a shape too small (a broadcast would hide it) or a weight at
    and below the positive-definite boundary."""
    rng = np.random.default_rng(3)
    A, B, C, Q, S, R = random_system(rng, n=4, m=2, p=3)
    stage_weights(A, B, C, Q, S, R)
    with pytest.raises(ValueError, match="A must be square and C must have 4 columns"):
        stage_weights(A[:, :3], B, C, Q, S, R)
    with pytest.raises(ValueError, match="A must be square and C must have 4 columns"):
        stage_weights(A, B, C[:, :3], Q, S, R)
    with pytest.raises(ValueError, match="Q and S must be 3x3"):
        stage_weights(A, B, C, Q[:2, :2], S, R)
    with pytest.raises(ValueError, match="Q and S must be 3x3"):
        stage_weights(A, B, C, Q, S[:2, :2], R)
    with pytest.raises(ValueError, match="R must be 2x2"):
        stage_weights(A, B, C, Q, S, R[:1, :1])
    for bad in (np.zeros((2, 2)), -np.eye(2), np.diag([1.0, 0.0]), np.diag([1.0, -1e-3])):
        with pytest.raises(ValueError, match="R must be symmetric positive definite"):
            stage_weights(A, B, C, Q, S, bad)
