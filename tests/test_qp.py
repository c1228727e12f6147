"""Condensed QP and constraint matrices against independent computations (the cost: tests/test_cost.py)."""


import numpy as np
import pytest

from rhc import condense, constraints, lqr_gain, stage_weights, terminal_weight


def random_system(rng, n=5, m=1, p=3):
    A = rng.normal(size=(n, n))
    A *= 0.95 / max(abs(np.linalg.eigvals(A)))
    B = rng.normal(size=(n, m))
    C = rng.normal(size=(p, n))
    Gq, Gs = rng.normal(size=(p, p)), rng.normal(size=(p, p))
    Q, S = Gq @ Gq.T, Gs @ Gs.T
    R = np.eye(m) * rng.uniform(0.1, 2.0)
    return A, B, C, Q, S, R


def brute_cost(A, B, Qbar, Rbar, Tbar, P, x0, U):
    """V_N of slides eq. (13) by simulating the dynamics (14)."""
    m = B.shape[1]
    x, V = x0.copy(), 0.0
    for j in range(U.size // m):
        u = U[j * m:(j + 1) * m]
        V += 0.5 * (x @ Qbar @ x + u @ Rbar @ u + 2 * u @ Tbar @ x)
        x = A @ x + B @ u
    return V + 0.5 * x @ P @ x


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("m", [1, 2])
def test_condense_matches_brute_force_polarisation(seed, m):
    rng = np.random.default_rng(seed)
    A, B, C, Q, S, R = random_system(rng, m=m)
    Qbar, Rbar, Tbar = stage_weights(A, B, C, Q, S, R)
    P = terminal_weight(A, B, Qbar, Rbar, Tbar)
    N = int(rng.integers(1, 12))
    H, F = condense(A, B, Qbar, Rbar, Tbar, P, N)
    nU, n = N * m, A.shape[0]
    zero_x, zero_u = np.zeros(n), np.zeros(nU)
    Hb = np.zeros((nU, nU))
    Fb = np.zeros((nU, n))
    eu, ex = np.eye(nU), np.eye(n)
    for i in range(nU):
        for j in range(nU):
            Hb[i, j] = (brute_cost(A, B, Qbar, Rbar, Tbar, P, zero_x, eu[i] + eu[j])
                        - brute_cost(A, B, Qbar, Rbar, Tbar, P, zero_x, eu[i])
                        - brute_cost(A, B, Qbar, Rbar, Tbar, P, zero_x, eu[j]))
        for k in range(n):
            Fb[i, k] = (brute_cost(A, B, Qbar, Rbar, Tbar, P, ex[k], eu[i])
                        - brute_cost(A, B, Qbar, Rbar, Tbar, P, ex[k], zero_u)
                        - brute_cost(A, B, Qbar, Rbar, Tbar, P, zero_x, eu[i]))
    assert np.abs(H - Hb).max() / np.abs(Hb).max() < 1e-9
    assert np.abs(F - Fb).max() / np.abs(Fb).max() < 1e-9


def finite_horizon_lq_first_move(A, B, Qbar, Rbar, Tbar, P, N, x0):
    """Backward Riccati recursion with cross term: the optimal u_0 of the N-step problem."""
    Pk = P
    K = None
    for _ in range(N):
        K = np.linalg.solve(Rbar + B.T @ Pk @ B, B.T @ Pk @ A + Tbar)
        Pk = Qbar + A.T @ Pk @ A - (A.T @ Pk @ B + Tbar.T) @ K
    return -K @ x0


@pytest.mark.parametrize("seed", range(4))
def test_unconstrained_optimum_is_lq_and_first_move_is_lqr_gain(seed):
    rng = np.random.default_rng(100 + seed)
    A, B, C, Q, S, R = random_system(rng)
    Qbar, Rbar, Tbar = stage_weights(A, B, C, Q, S, R)
    P = terminal_weight(A, B, Qbar, Rbar, Tbar)
    # P solves the DARE with cross term.
    K = lqr_gain(A, B, Rbar, Tbar, P)
    resid = A.T @ P @ A + Qbar - (A.T @ P @ B + Tbar.T) @ K - P
    assert np.abs(resid).max() < 1e-9 * np.abs(P).max()
    P_other = 3.0 * np.eye(5)
    for N in range(1, 21):
        x0 = rng.normal(size=5)
        H, F = condense(A, B, Qbar, Rbar, Tbar, P, N)
        U = -np.linalg.solve(H, F @ x0)
        np.testing.assert_allclose(U[:1], -K @ x0, rtol=1e-8, atol=1e-10)
        # With an arbitrary terminal weight the first move is the finite-horizon LQ one.
        H2, F2 = condense(A, B, Qbar, Rbar, Tbar, P_other, N)
        U2 = -np.linalg.solve(H2, F2 @ x0)
        np.testing.assert_allclose(U2[:1], finite_horizon_lq_first_move(A, B, Qbar, Rbar, Tbar, P_other, N, x0),
                                   rtol=1e-8, atol=1e-10)


def test_constraints_encode_magnitude_and_rate_bounds():
    N, umax, du, up = 4, 0.4, 0.09, 0.3
    L, W = constraints(N, umax, du, up)
    assert L.shape == (4 * N, N)
    # Lower rate block carries -u_prev + du_max (the slides print M_rate twice).
    assert W[3 * N] == pytest.approx(-up + du)
    assert W[N] == pytest.approx(up + du)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        U = rng.uniform(-0.6, 0.6, N)
        steps = np.diff(np.concatenate(([up], U)))
        expected = bool(np.all(np.abs(U) <= umax) and np.all(np.abs(steps) <= du))
        assert bool(np.all(L @ U <= W)) == expected


@pytest.mark.parametrize("kwargs,match", [
    (dict(N=0, u_max=1, du_max=1, u_prev=0), "horizon"),
    (dict(N=3, u_max=0, du_max=1, u_prev=0), "u_max"),
    (dict(N=3, u_max=1, du_max=-1, u_prev=0), "du_max"),
    (dict(N=3, u_max=1, du_max=1, u_prev=np.nan), "u_prev"),
    (dict(N=201, u_max=1, du_max=1, u_prev=0), "horizon"),
])
def test_constraints_reject_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        constraints(**kwargs)


def test_non_integer_horizon_is_a_type_error():
    with pytest.raises(TypeError, match="horizon"):
        constraints(N=2.5, u_max=1, du_max=1, u_prev=0)


def test_rudder_bounds_refuse_a_zero_or_non_finite_limit_and_write_the_rate_rows_about_u_prev():
    """A rudder limit of 0 leaves no command at all: refused, as are NaN and inf; the rows are
    ``[-u_max] <= U <= [u_max]`` and ``-du_max <= u_j - u_{j-1} <= du_max`` with ``u_{-1} = u_prev``."""
    from rhc.qp import rudder_bounds

    for u_max, du_max, what in ((0.0, 0.1, "u_max"), (0.4, 0.0, "du_max"), (np.nan, 0.1, "u_max"),
                                (0.4, np.inf, "du_max")):
        with pytest.raises(ValueError, match=f"{what} must be positive"):
            rudder_bounds(4, u_max, du_max, 0.0)
    with pytest.raises(ValueError, match="u_prev must be finite"):
        rudder_bounds(4, 0.4, 0.1, np.nan)
    A, lower, upper = rudder_bounds(3, 0.4, 0.1, 0.05)
    np.testing.assert_array_equal(A, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0], [-1, 1, 0], [0, -1, 1]])
    np.testing.assert_allclose(upper, [0.4, 0.4, 0.4, 0.15, 0.1, 0.1])
    np.testing.assert_allclose(lower, [-0.4, -0.4, -0.4, -0.05, -0.1, -0.1])


def test_the_horizon_range_is_closed_at_both_ends():
    """``check_horizon`` takes 1..MAX_HORIZON = 200 samples, both ends included; 0 and 201 are refused."""
    from rhc.qp import MAX_HORIZON, check_horizon

    assert MAX_HORIZON == 200
    assert check_horizon(1) == 1 and check_horizon(200) == 200 and check_horizon(np.int64(200)) == 200
    for bad in (0, 201):
        with pytest.raises(ValueError, match=rf"horizon N must be in 1..200 samples, got {bad}"):
            check_horizon(bad)


@pytest.mark.parametrize("scale", [1.0, 0.5, 1e-2])
def test_the_soft_rows_bound_g_u_within_z_max_plus_scale_times_t(scale):
    """``slack_rows``: over ``[U; t]``, ``-inf <= G U - scale t <= z_max`` and ``-z_max <= G U + scale t <= inf``,
    i.e. ``|G U| <= z_max + scale t`` row by row, checked against the inequality itself at random points (one
    ``z_max`` per row and a scalar); ``scale`` defaults to 1."""
    from rhc.qp import slack_rows

    rng = np.random.default_rng(5)
    G, z_max = rng.normal(size=(4, 3)), np.array([0.1, 0.2, 0.3, 0.4])
    A, lower, upper = slack_rows(G, z_max, scale)
    assert A.shape == (8, 4)
    for _ in range(200):
        U, t = rng.normal(size=3), abs(rng.normal())
        inside = np.all(lower - 1e-12 <= A @ np.append(U, t)) and np.all(A @ np.append(U, t) <= upper + 1e-12)
        assert inside == bool(np.all(np.abs(G @ U) <= z_max + scale * t))
    np.testing.assert_array_equal(A[:4, 3], np.full(4, -scale))
    np.testing.assert_array_equal(A[4:, 3], np.full(4, scale))
    np.testing.assert_array_equal(slack_rows(G, 0.2)[0], slack_rows(G, [0.2] * 4, 1.0)[0])
    np.testing.assert_array_equal(slack_rows(G, 0.2)[2][:4], np.full(4, 0.2))
