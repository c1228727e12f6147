"""RHCController: OSQP against a second solver, KKT conditions, and bound safety in every case."""

import copy
import pickle

import numpy as np
import pytest
import qpsolvers
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from plant.units import DEG
from rhc import RHCController, constraints

# Tight tolerances and a budget no solve reaches: the reference plans of the comparisons.
TIGHT = {"osqp_settings": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "check_termination": 1},
         "iteration_budget": 200000}
UMAX, DU = 25 * DEG, 20 * DEG * 0.25


def active_instance(rng):
    """A state large enough that the unconstrained plan violates magnitude and rate bounds."""
    x0 = rng.normal(size=7) * np.array([0.5, 0.1, 0.02, 0.3, 0.1, 0.3, 0.2]) * rng.uniform(0.5, 3.0)
    return x0, rng.uniform(-UMAX, UMAX)


@pytest.mark.parametrize("solver", ["quadprog", "daqp"])
@pytest.mark.parametrize("N", [1, 5, 10, 20])
def test_osqp_matches_second_solver_and_kkt(beam_model, noise, solver, N):
    ctrl = RHCController(beam_model, *noise, horizon=N, **TIGHT)
    rng = np.random.default_rng(N)
    n_active = 0
    for _ in range(15):
        x0, u_prev = active_instance(rng)
        U = ctrl.solve(x0, u_prev)
        assert ctrl.last_status == "solved"
        L, W = constraints(N, UMAX, DU, u_prev)
        q = ctrl.F @ x0
        sol = qpsolvers.solve_problem(qpsolvers.Problem(ctrl.H, q, L, W), solver=solver)
        assert sol.found
        ref = sol.x
        obj_u, obj_ref = 0.5 * U @ ctrl.H @ U + q @ U, 0.5 * ref @ ctrl.H @ ref + q @ ref
        assert abs(obj_u - obj_ref) <= 1e-6 * max(1.0, abs(obj_ref))
        np.testing.assert_allclose(U, ref, atol=1e-6)
        # KKT from the reference multipliers: stationarity, dual feasibility, complementarity.
        z = sol.z
        assert np.abs(ctrl.H @ ref + q + L.T @ z).max() < 1e-6 * max(1.0, np.abs(q).max())
        assert z.min() > -1e-8
        slack = W - L @ ref
        # The reference solver's own feasibility tolerance (DAQP meets it to ~1e-7 rad on the load model).
        assert slack.min() > -1e-6
        assert np.abs(z * slack).max() < 1e-8
        n_active += int(np.sum(slack < 1e-9))
    assert n_active > 0  # the instances really exercise the constraints


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    x=st.lists(st.floats(-2.0, 2.0), min_size=7, max_size=7),
    u_prev=st.floats(-UMAX, UMAX),
    N=st.integers(1, 20),
)
def test_command_respects_bounds_and_qp_is_feasible(beam_model, noise, x, u_prev, N):
    # Solved cold from an arbitrary state, where OSQP may need more than its loop budget.
    ctrl = RHCController(beam_model, *noise, horizon=N, iteration_budget=20000)
    plan = ctrl.solve(np.array(x), u_prev)
    assert ctrl.last_status == "solved" and not ctrl.last_used_fallback
    assert abs(plan[0]) <= UMAX and abs(plan[0] - u_prev) <= DU
    steps = np.diff(np.concatenate(([u_prev], plan)))
    assert np.all(np.abs(plan) <= UMAX) and np.all(np.abs(steps) <= DU + 1e-5)
    # With the default budget the step is solved or, stopped by it, the fallback: within both bounds either way.
    default = RHCController(beam_model, *noise, horizon=N)
    first = default.solve(np.array(x), u_prev)[0]
    assert abs(first) <= UMAX and abs(first - u_prev) <= DU
    assert default.last_status == "solved" or default.fault_counts["budget_exceeded"] == 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    ys=st.lists(st.lists(st.one_of(st.floats(-1.0, 1.0), st.just(np.nan)), min_size=4, max_size=4),
                min_size=1, max_size=15),
    overrides=st.lists(st.one_of(st.none(), st.floats(-2.0, 2.0), st.just(np.nan)), min_size=1, max_size=15),
)
def test_step_never_leaves_bounds_with_dropouts_and_overrides(beam_model, noise, ys, overrides):
    ctrl = RHCController(beam_model, *noise, horizon=10)
    prev = 0.0
    for k, y in enumerate(ys):
        ov = overrides[k % len(overrides)]
        if ov is not None and np.isfinite(ov):
            prev = min(max(ov, -UMAX), UMAX)  # documented: an out-of-range previous command is clipped
        u = ctrl.step(y, u_prev=ov)
        assert np.isfinite(u)
        assert abs(u) <= UMAX
        assert abs(u - prev) <= DU
        assert np.all(np.isfinite(ctrl.kalman.x))
        prev = u


def test_daqp_backend_gives_the_same_commands(beam_model, noise):
    a = RHCController(beam_model, *noise, **TIGHT)
    b = RHCController(beam_model, *noise, solver="daqp")
    rng = np.random.default_rng(8)
    for _ in range(40):
        y = rng.normal(size=4) * np.array([0.1, 0.01, 0.2, 0.05])
        ua, ub = a.step(y), b.step(y)
        assert b.last_status == "solved"
        assert ua == pytest.approx(ub, abs=1e-7)
    with pytest.raises(ValueError, match="solver"):
        RHCController(beam_model, *noise, solver="cvxopt")


def test_solver_failure_uses_fallback_within_bounds(beam_model, noise):
    ctrl = RHCController(beam_model, *noise, horizon=10, iteration_budget=1,
                         osqp_settings={"check_termination": 1})
    prev = 0.0
    y = np.array([0.05, 0.0, 0.3, 0.0])
    for _ in range(20):
        u = ctrl.step(y)
        assert ctrl.last_used_fallback and ctrl.last_status != "solved"
        assert abs(u) <= UMAX and abs(u - prev) <= DU
        prev = u
    assert ctrl.fallback_count == 20 and ctrl.fault_counts["budget_exceeded"] == 20
    # With no plan to shift, the fallback holds the rudder at zero.
    assert prev == 0.0


@pytest.mark.parametrize("solver, budget", [("osqp", {"iteration_budget": 1}), ("daqp", {"iteration_budget": 1}),
                                            ("osqp", {"time_budget": 1e-9})])
def test_a_solve_stopped_by_the_budget_is_not_applied(beam_model, noise, solver, budget):
    """A step whose solve the budget stops returns the fallback (with no plan to shift: the rudder held at 0),
    counted as budget_exceeded in fault_counts and telemetry; the same step without the budget solves."""
    y = np.array([0.05, 0.0, 0.3, 0.0])
    free = RHCController(beam_model, *noise, horizon=10, solver=solver)
    limited = RHCController(beam_model, *noise, horizon=10, solver=solver, **budget)
    assert abs(free.step(y)) == pytest.approx(DU, abs=1e-6) and free.last_status == "solved"
    assert free.telemetry.fault_counts["budget_exceeded"] == 0
    assert limited.step(y) == 0.0
    assert limited.last_status.startswith("budget exceeded") and limited.telemetry.used_fallback
    assert limited.telemetry.fault_counts["budget_exceeded"] == 1 and limited.fallback_count == 1


def test_fallback_shifts_previous_plan_then_moves_toward_zero(beam_model, noise):
    """Through the public API: a solved step leaves a plan; a failing backend then shifts it, and when the shifted
    plan is infeasible from the previous command, holds and moves toward zero at the rate limit."""
    ctrl = RHCController(beam_model, *noise, horizon=5)
    y = np.array([0.05, 0.0, 0.3, 0.0])
    ctrl.step(y)
    plan = ctrl.predicted_inputs
    solve = ctrl.backend.solve
    ctrl.backend.solve = lambda *a: (None, False, "injected failure", 0)
    u = ctrl.step(y)
    # The shifted plan, projected exactly onto the bounds (OSQP met them to ~1e-6 beyond the first move).
    assert ctrl.last_used_fallback and u == pytest.approx(plan[1], abs=1e-5)
    np.testing.assert_allclose(ctrl.predicted_inputs[:4], plan[1:], atol=1e-5)
    u = ctrl.step(y, u_prev=-0.3)  # the shifted plan is not reachable from -0.3
    assert u == pytest.approx(-0.3 + DU)
    np.testing.assert_allclose(ctrl.predicted_inputs, [min(0.0, -0.3 + DU * (j + 1)) for j in range(5)])
    assert ctrl.telemetry.fallback_count == 2 and ctrl.fault_counts["solver_not_solved"] == 2
    ctrl.backend.solve = solve


@pytest.mark.parametrize("name, tol", [("osqp", 1e-4), ("quadprog", 2e-6), ("daqp", 2e-6)])
def test_qpsolvers_backend_gives_the_same_plan(beam_model, noise, name, tol):
    """solver="qpsolvers:<name>" solves the same QP (16) as the persistent OSQP backend."""
    rng = np.random.default_rng(7)
    ref = RHCController(beam_model, *noise, horizon=10, **TIGHT)
    other = RHCController(beam_model, *noise, horizon=10, solver=f"qpsolvers:{name}")
    assert other.backend.name == f"qpsolvers:{name}"
    for _ in range(10):
        x0, u_prev = active_instance(rng)
        # The active-set solvers are exact; OSQP through qpsolvers runs with the default eps of 1e-6.
        np.testing.assert_allclose(other.solve(x0, u_prev), ref.solve(x0, u_prev), atol=tol)
        assert other.last_status == "solved"
    with pytest.raises(ValueError, match="not installed"):
        RHCController(beam_model, *noise, solver="qpsolvers:no-such-solver")


def test_out_of_range_previous_command_is_clipped_not_propagated(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    u = ctrl.step([0.0, 0.0, -0.2, 0.0], u_prev=40 * DEG)
    assert UMAX - DU <= u <= UMAX


def test_bad_construction_arguments(beam_model, noise):
    with pytest.raises(ValueError, match="horizon"):
        RHCController(beam_model, *noise, horizon=0)
    with pytest.raises(ValueError, match="u_max"):
        RHCController(beam_model, *noise, u_max=0.0)
    with pytest.raises(ValueError, match="rate"):
        RHCController(beam_model, *noise, rate=-1.0)
    with pytest.raises(ValueError, match="y must be"):
        RHCController(beam_model, *noise).step([0.0, 0.0])
    with pytest.raises(ValueError, match="u_prev"):
        RHCController(beam_model, *noise).solve(np.zeros(7), np.nan)
    with pytest.raises(ValueError, match="x0"):
        RHCController(beam_model, *noise).solve(np.zeros(5), 0.0)


def test_reset_gives_identical_runs(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    rng = np.random.default_rng(3)
    ys = rng.normal(size=(30, 4)) * 0.05
    first = [ctrl.step(y) for y in ys]
    ctrl.reset()
    second = [ctrl.step(y) for y in ys]
    np.testing.assert_allclose(first, second, atol=1e-12)


def test_the_backends_name_what_their_solver_rejects():
    """OSQP's own settings check (alpha must lie in (0, 2)) raises its OSQPException, which the backend turns
    into a ValueError naming ``osqp_settings``; a qpsolvers name is everything after the first colon."""
    import osqp

    from rhc.backends import OSQPBackend, make_backend

    H, A, lo, hi = np.eye(2), np.eye(2), -np.ones(2), np.ones(2)
    with pytest.raises(ValueError, match="osqp_settings rejected by OSQP") as exc:
        OSQPBackend(H, A, lo, hi, {"alpha": 5.0}, 10, None)
    assert isinstance(exc.value.__cause__, osqp.OSQPException)
    with pytest.raises(ValueError, match=r"solver='qpsolvers:no:such': 'no:such' is not installed"):
        make_backend("qpsolvers:no:such", H, A, lo, hi, {}, 10)


def test_each_backend_hands_its_solver_the_step_s_budget_and_reports_what_it_solved():
    """The budgets as each solver reads them back: OSQP's ``max_iter`` and ``time_limit`` (its 1e10 s when no
    time budget), DAQP's ``iter_limit`` and ``time_limit`` (0: none). The QP ``min U'U - 4 u_0 + u_1`` on the
    box ``|u| <= 1`` with ``u_0 - u_1 <= 1`` has its minimum at (1, 0) (the box holds u_0, then u_1 >= 0 holds
    u_1, whose free minimum -1/2 lies below); every backend returns it, qpsolvers reporting 0 iterations (it
    does not say)."""
    from rhc.backends import DAQPBackend, OSQPBackend, make_backend

    H, A = 2 * np.eye(2), np.vstack([np.eye(2), [[1.0, -1.0]]])
    lo, hi = np.array([-1.0, -1.0, -np.inf]), np.array([1.0, 1.0, 1.0])
    q = np.array([-4.0, 1.0])
    osqp_settings = {"eps_abs": 1e-9, "eps_rel": 1e-9, "verbose": False}
    for budget in (None, 0.003):
        o = OSQPBackend(H, A, lo, hi, osqp_settings, 77, budget)
        assert (o._solver.settings.max_iter, o._solver.settings.time_limit) == (77, 1e10 if budget is None else budget)
        d = DAQPBackend(H, A, lo, hi, 33, budget)
        assert (d._solver.settings["iter_limit"], d._solver.settings["time_limit"]) == (33, budget or 0.0)
    for backend in (OSQPBackend(H, A, lo, hi, osqp_settings, 500, None), DAQPBackend(H, A, lo, hi, 50, None),
                    make_backend("qpsolvers:quadprog", H, A, lo, hi, {}, 10)):
        x, ok, status, iterations = backend.solve(q, lo, hi, np.zeros(2))
        np.testing.assert_allclose(x, [1.0, 0.0], atol=1e-7)
        assert ok and status == "solved" and (iterations == 0) == backend.name.startswith("qpsolvers"), backend.name


@pytest.mark.parametrize("flag, ok, status", [(1, True, "solved"), (2, False, "daqp exitflag 2"),
                                              (-1, False, "daqp exitflag -1"),
                                              (-4, False, "budget exceeded: daqp exitflag -4"),
                                              (-7, False, "budget exceeded: daqp exitflag -7")])
def test_only_daqp_s_optimal_exit_counts_as_solved(flag, ok, status):
    """DAQP's exit flags (its docs: 1 optimal, 2 soft-optimal, i.e. soft constraints given up, -1 infeasible,
    -4 its iteration limit, -7 its time limit): only 1 is a solution the controller may apply; any other flag
    is named in the status, the two limits as the step's budget."""
    from rhc.backends import DAQPBackend

    backend = DAQPBackend(2 * np.eye(2), np.vstack([np.eye(2), [[1.0, -1.0]]]), -np.ones(3), np.ones(3), 50, None)

    class Reports:
        def update(self, **_):
            pass

        def solve(self):
            return np.zeros(2), 0.0, flag, {"iterations": 4}

    backend._solver = Reports()
    assert backend.solve(np.zeros(2), -np.ones(3), np.ones(3), np.zeros(2))[1:] == (ok, status, 4)


def test_the_default_iteration_budgets_are_the_documented_ones(beam_model, noise):
    """OSQP: 500 a step, 4000 with a heading limit; DAQP: 5 per QP variable, at least 100 (N = 10: 100;
    N = 30: 150; a soft heading limit adds one slack variable, N = 30: 31 variables, 155)."""
    from rhc.controller import (
        DAQP_ITERATIONS_PER_VARIABLE,
        DAQP_MIN_ITERATION_BUDGET,
        OSQP_HEADING_ITERATION_BUDGET,
        OSQP_ITERATION_BUDGET,
    )

    assert (OSQP_ITERATION_BUDGET, OSQP_HEADING_ITERATION_BUDGET) == (500, 4000)
    assert (DAQP_ITERATIONS_PER_VARIABLE, DAQP_MIN_ITERATION_BUDGET) == (5, 100)
    Q, R = noise
    assert RHCController(beam_model, Q, R, horizon=10, solver="osqp").iteration_budget == 500
    assert RHCController(beam_model, Q, R, horizon=10, solver="osqp",
                         heading_limit=0.1).iteration_budget == 4000
    assert RHCController(beam_model, Q, R, horizon=10, solver="daqp").iteration_budget == 100
    assert RHCController(beam_model, Q, R, horizon=30, solver="daqp").iteration_budget == 150
    soft = RHCController(beam_model, Q, R, horizon=30, solver="daqp", heading_limit=0.1)
    assert soft._nvar == 31 and soft.iteration_budget == 155


def test_a_model_built_from_matrices_gets_the_documented_rudder_limits(beam_model, noise):
    """Without limits in the model (built from matrices) and none given: 25 deg and 20 deg/s, the slides'
    rudder; a model of a hull carries the hull's own (the naval vessel's are the same numbers); given ones win."""
    from dataclasses import replace

    bare = replace(beam_model, u_max=None, rate=None)
    ctrl = RHCController(bare, *noise, horizon=10)
    assert ctrl.u_max == pytest.approx(np.radians(25), rel=1e-15)
    assert ctrl.du_max == pytest.approx(np.radians(20) * 0.25, rel=1e-15)
    given = RHCController(bare, *noise, horizon=10, u_max=0.3, rate=0.1)
    assert (given.u_max, given.du_max) == (0.3, pytest.approx(0.025))


@pytest.mark.parametrize("settings, message", [
    ({"eps_abs": -1e-6}, r"osqp_settings\['eps_abs'\] must be a finite number >= 0, got -1e-06"),
    ({"rho": float("inf")}, r"osqp_settings\['rho'\] must be a finite number >= 0, got inf"),
    ({"sigma": "1e-6"}, r"osqp_settings\['sigma'\] must be a finite number >= 0, got '1e-6'"),
    ({"scaling": 2.5}, r"osqp_settings\['scaling'\] must be a whole number >= 0, got 2.5"),
    ({"max_iter": 10}, r"osqp_settings\['max_iter'\]: give the step's budget as iteration_budget="),
])
def test_osqp_settings_are_checked_by_name(beam_model, noise, settings, message):
    with pytest.raises(ValueError, match=message):
        RHCController(beam_model, *noise, horizon=10, osqp_settings=settings)


def test_the_solve_time_is_the_solve_s_own(beam_model, noise):
    """``last_solve_time`` is the backend's solve, timed around it: positive and within the whole step's wall
    time (a clock reading added instead of subtracted would be the machine's uptime)."""
    import time

    ctrl = RHCController(beam_model, *noise, horizon=10)
    t0 = time.perf_counter()
    ctrl.step(np.array([0.01, 0.001, 0.02, 0.0]))
    wall = time.perf_counter() - t0
    assert 0.0 < ctrl.last_solve_time <= wall


@pytest.mark.parametrize("constraint", ["soft", "hard"])
def test_a_preview_shifts_the_heading_rows_by_its_simulated_heading_response(noise, constraint):
    """With a heading limit and a preview, each heading row's bound moves by the heading's response to the
    preview's load correction ``w`` (``G_w w``): here ``G_w`` by simulating ``x+ = A x + E_w w_i`` for each unit
    ``w_i`` from rest and reading ``psi`` (not ``rhc.qp.output_prediction``)."""
    from conftest import AR_BEAM

    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from plant.sensors.preview import Preview
    from rhc import AugmentedModel

    model = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))
    Q = np.diag([1e-6, 1e-7, 1e-8, 1e-7, 1e-8] + [1e-5] + [1e-12] * (model.n - 6))
    N = 12
    ctrl = RHCController(model, Q, noise[1], horizon=N, heading_limit=0.1, heading_constraint=constraint)
    E = np.zeros(model.n)
    E[:model.hull_size] = model.load_input[:, 0]
    i_psi = model.index("psi")
    G_w = np.zeros((N, N))
    for i in range(N):
        x = np.zeros(model.n)
        for j in range(N):
            x = model.A @ x + (E if j == i else 0.0)
            G_w[j, i] = x[i_psi]
    y = np.array([0.002, 0.0001, 0.005, 0.001])
    ctrl.step(y)
    rows = ctrl._heading_rows
    x0 = ctrl.kalman.x.copy()
    lead = np.arange(0.0, 6.0, 0.25)
    ctrl.step(None, preview=Preview(lead, np.full(lead.size, 0.0), age=0.0, latency=0.0, update_period=0.25))
    lo_0, hi_0 = ctrl._l[rows].copy(), ctrl._u[rows].copy()
    fusion = ctrl._fusion
    w = fusion.fuse(Preview(lead, np.full(lead.size, 0.01), age=0.0, latency=0.0, update_period=0.25), x0)[1]
    w0 = fusion.fuse(Preview(lead, np.full(lead.size, 0.0), age=0.0, latency=0.0, update_period=0.25), x0)[1]
    ctrl.kalman.reset(x0)
    ctrl.step(None, preview=Preview(lead, np.full(lead.size, 0.01), age=0.0, latency=0.0, update_period=0.25))
    # Each row's finite side (a soft limit's slack rows are one-sided: the other side is infinite).
    finite = np.isfinite(lo_0)
    shift = np.where(finite, lo_0, hi_0) - np.where(finite, ctrl._l[rows], ctrl._u[rows])
    shift = shift.reshape(-1, N)
    for block in shift:  # hard: one block of N heading rows; soft: two (upper and lower slack rows)
        np.testing.assert_allclose(block, G_w @ (w - w0), rtol=1e-9, atol=1e-12)


def test_a_solver_name_built_at_run_time_is_the_same_name():
    """Names are compared by value: a ``"daqp"`` read from a file or joined from parts is DAQP."""
    from rhc.backends import DAQPBackend, make_backend

    name = "".join(["da", "qp"])
    H, A = 2 * np.eye(2), np.vstack([np.eye(2), [[1.0, -1.0]]])
    assert isinstance(make_backend(name, H, A, -np.ones(3), np.ones(3), {}, 10), DAQPBackend)


def test_a_step_with_one_period_of_latency_plans_from_the_state_one_period_ahead(beam_model, noise):
    """``command_delay=1``: update with ``y_k`` (eq. (18)), predict across the period with the command already
    acting, ``x_{k+1|k} = A x_{k|k} + B u_{k-1}`` (eq. (17)), and apply the first move of the unconstrained
    optimum ``-H^-1 F x_{k+1|k}`` of the QP (16) (small motions keep the bounds inactive). The filter is
    filterpy's own KalmanFilter; the delay-free step's commands differ from these."""
    from filterpy.kalman import KalmanFilter

    m = beam_model
    ctrl = RHCController(m, *noise, horizon=10, solver="daqp", command_delay=1)
    now = RHCController(m, *noise, horizon=10, solver="daqp")
    kf = KalmanFilter(dim_x=m.n, dim_z=4, dim_u=1)
    kf.F, kf.B, kf.H, (kf.Q, kf.R) = m.A, m.B, m.C, noise
    kf.x, kf.P = np.zeros((m.n, 1)), ctrl.kalman.P
    # Fixed measurements that do not answer the rudder: a short record, before the loop inside the filter grows.
    t = np.arange(16) * m.Ts
    Y = 2e-4 * np.column_stack([np.cos(0.9 * t), 0.1 * np.sin(0.3 * t), np.sin(0.9 * t), 0.2 * np.sin(0.2 * t)])
    # Handed over with the open loop's last command acting: the first period is predicted with it.
    u_prev, apart = 0.02 * DU, 0.0
    ctrl.u_prev = now.u_prev = u_prev
    for y in Y:
        u = ctrl.step(y)
        kf.update(y[:, None])
        kf.predict(u=np.array([[u_prev]]))
        expected = -np.linalg.solve(ctrl.H, ctrl.F @ kf.x[:, 0])[0]
        assert abs(expected) < UMAX and abs(expected - u_prev) < DU
        assert u == pytest.approx(expected, abs=1e-9)
        apart = max(apart, abs(now.step(y) - u))
        u_prev = u
    assert apart > 1e-3 * DEG


@pytest.mark.parametrize("delay", [2, -1, True, 0.5, "1"])
def test_a_command_delay_other_than_0_or_1_periods_is_refused(beam_model, noise, delay):
    with pytest.raises(ValueError, match="command_delay must be 0 or 1"):
        RHCController(beam_model, *noise, command_delay=delay)


def test_a_fresh_controller_reports_that_nothing_ran_and_the_rate_bound_stops_at_2_rad_s(beam_model, noise):
    """After construction (a reset) the telemetry is "not run", 0 iterations, 0 s, no fallback; a rate up to
    ``MAX_RATE`` = 2 rad/s (115 deg/s) is a rate, beyond it degrees are suspected; an OSQP tolerance of 0 is a
    tolerance (``>= 0``), a negative one is not."""
    from rhc.controller import MAX_RATE

    ctrl = RHCController(beam_model, *noise)
    tel = ctrl.telemetry
    assert (tel.status, tel.iterations, tel.solve_time, tel.used_fallback, tel.fallback_count) == (
        "not run", 0, 0.0, False, 0)
    assert MAX_RATE == 2.0
    assert RHCController(beam_model, *noise, rate=1.5).du_max == pytest.approx(1.5 * beam_model.Ts)
    with pytest.raises(ValueError, match="rate"):
        RHCController(beam_model, *noise, rate=2.5)
    assert RHCController(beam_model, *noise, osqp_settings={"eps_abs": 0.0}).osqp_settings["eps_abs"] == 0.0
    with pytest.raises(ValueError, match=r"osqp_settings\['eps_abs'\] must be a finite number >= 0"):
        RHCController(beam_model, *noise, osqp_settings={"eps_abs": -1e-6})
    # A count of 0 is a count (OSQP's scaling 0: no scaling), -1 is not.
    assert RHCController(beam_model, *noise, osqp_settings={"scaling": 0}).osqp_settings["scaling"] == 0
    with pytest.raises(ValueError, match=r"osqp_settings\['scaling'\] must be a whole number >= 0, got -1"):
        RHCController(beam_model, *noise, osqp_settings={"scaling": -1})


def _open_loop_record(model, noise, steps: int, seed: int = 5):
    """``steps`` rows of the model's own measurements under a sinusoidal open-loop rudder, with its noises."""
    Q, R = noise
    rng = np.random.default_rng(seed)
    x, ys, us = np.zeros(model.n), [], []
    for k in range(steps):
        u = 0.05 * np.sin(0.3 * k)
        ys.append(model.C @ x + rng.normal(size=4) * np.sqrt(np.diag(R)))
        us.append(u)
        x = model.A @ x + model.B[:, 0] * u + rng.normal(size=model.n) * np.sqrt(np.diag(Q))
    return np.array(ys), np.array(us), x


def test_warm_start_is_the_kalman_recursion_over_the_record_from_zero(beam_model, noise):
    """Eqs. (17)-(18) by hand with the stationary gain from scipy's DARE, from a zero state: the warmed filter's
    prior after a clean record of 60 rows; the previous command is the record's last."""
    from scipy.linalg import solve_discrete_are

    m, (Q, R) = beam_model, noise
    y, u, _ = _open_loop_record(m, noise, 60)
    ctrl = RHCController(m, Q, R)
    ctrl.warm_start(y, u)
    P = solve_discrete_are(m.A.T, m.C.T, Q, R)
    L = P @ m.C.T @ np.linalg.inv(m.C @ P @ m.C.T + R)
    x = np.zeros(m.n)
    for yk, uk in zip(y, u, strict=True):
        x = m.A @ (x + L @ (yk - m.C @ x)) + m.B[:, 0] * uk
    np.testing.assert_allclose(ctrl.kalman.x, x, rtol=1e-9, atol=1e-12)
    assert ctrl.u_prev == u[-1] and ctrl.steps == 0


def test_a_warmed_filter_gates_a_corrupt_first_frame_where_a_restart_from_the_same_state_cannot(beam_model, noise):
    """After ``warm_start`` over 60 rows the gate is open at the first live step: a frame whose roll is 11 deg
    off is rejected whole (4 channels) and the command is the one a step without measurement gives. A
    ``reset`` to the same estimate is a restart from a guess: its gate waits ``reinit_after`` samples and the
    frame goes in. The record's own rejections (a dropout and an out-of-range roll) are not counted."""
    m, (Q, R) = beam_model, noise
    y, u, x_true = _open_loop_record(m, noise, 60)
    y[20, 2], y[30, 0] = np.nan, 10.0
    ctrl = RHCController(m, Q, R)
    ctrl.warm_start(y, u)
    assert sum(ctrl.fault_counts.values()) == 0
    assert ctrl.kalman.skipped_updates == ctrl.kalman.partial_updates == 0
    restarted, blind = RHCController(m, Q, R), RHCController(m, Q, R)
    blind.warm_start(y, u)
    restarted.reset(ctrl.kalman.x)
    restarted.u_prev = ctrl.u_prev
    corrupt = m.C @ x_true + np.array([0.0, 0.0, 0.2, 0.0])  # a roll 11 deg off, well inside its range
    u_gated = ctrl.step(corrupt)
    assert ctrl.fault_counts["measurement_gated"] == 4
    assert u_gated == pytest.approx(blind.step(None), abs=1e-12)
    restarted.step(corrupt)
    assert restarted.fault_counts["measurement_gated"] == 0


@pytest.mark.parametrize("last", [0.5 * UMAX, 2 * UMAX, -2 * UMAX])
def test_warm_start_takes_the_records_last_command_within_the_rudder_limit(beam_model, noise, last):
    y, u, _ = _open_loop_record(beam_model, noise, 12)
    u[-1] = last
    ctrl = RHCController(beam_model, *noise)
    ctrl.warm_start(y, u)
    assert ctrl.u_prev == min(max(last, -UMAX), UMAX)


@pytest.mark.parametrize("y, u, match", [
    (np.zeros((0, 4)), np.zeros(0), "empty"),
    (np.zeros((5, 3)), np.zeros(5), r"y must be \(n, 4\) and u \(n,\)"),
    (np.zeros((5, 4)), np.zeros(4), r"y must be \(n, 4\) and u \(n,\)"),
    (np.zeros((5, 4)), np.zeros((5, 1)), r"y must be \(n, 4\) and u \(n,\)"),
    (np.zeros((5, 4)), np.array([0.0, 0.0, np.inf, 0.0, 0.0]), "u .* must be finite"),
])
def test_warm_start_refuses_a_record_it_cannot_run_the_filter_over(beam_model, noise, y, u, match):
    ctrl = RHCController(beam_model, *noise)
    with pytest.raises(ValueError, match=match):
        ctrl.warm_start(y, u)
    assert ctrl.steps == 0 and ctrl.kalman._since_reset == 0  # nothing was half-done


def test_the_rudder_and_heading_bounds_are_accepted_up_to_a_quarter_turn_and_refused_beyond(beam_model, noise):
    """``u_max`` and ``heading_limit`` in rad: pi/2 is accepted, a hair beyond is refused as degrees; so is a
    ``rate`` a hair beyond ``MAX_RATE`` = 2 rad/s, which is accepted."""
    import math

    for name, kwargs in (("u_max", {"solver": "daqp"}), ("heading_limit", {"u_max": 0.4})):
        ctrl = RHCController(beam_model, *noise, **{name: math.pi / 2}, **kwargs)
        assert getattr(ctrl, name) == math.pi / 2
        with pytest.raises(ValueError, match=rf"{name} = 1.5707963\d* rad looks like degrees: .* at most 1.57 rad"):
            RHCController(beam_model, *noise, **{name: math.nextafter(math.pi / 2, 4.0)}, **kwargs)
    assert RHCController(beam_model, *noise, rate=2.0).du_max == 2.0 * beam_model.Ts
    with pytest.raises(ValueError, match=r"rate = 2.0000000\d* rad/s looks like degrees"):
        RHCController(beam_model, *noise, rate=math.nextafter(2.0, 3.0))


def test_auto_is_osqp_up_to_a_horizon_of_20_on_the_hull_alone_and_daqp_beyond_with_a_limit_or_a_servo(noise):
    """``solver="auto"``: OSQP for N <= 20 without a heading limit on a model whose hull has 5 states, DAQP at
    N = 21, with a heading limit, or with the servo state in the model."""
    from estimation import ar_companion
    from plant import NavalVessel, Rudder
    from rhc import AugmentedModel

    Q, R = noise
    hull = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(np.array([1.68, -0.78])))
    servo = AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(np.array([1.68, -0.78])),
                                         servo=0.5)
    assert hull.hull_size == 5 and servo.hull_size == 6
    Qs = np.diag(np.r_[np.diag(Q)[:5], 1e-8, np.diag(Q)[5:]])
    assert RHCController(hull, Q, R, horizon=20).solver == "osqp"
    assert RHCController(hull, Q, R, horizon=21).solver == "daqp"
    assert RHCController(hull, Q, R, horizon=10, heading_limit=0.1).solver == "daqp"
    assert RHCController(servo, Qs, R, horizon=10).solver == "daqp"


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy, pickle.dumps])
def test_a_controller_is_not_copied_or_pickled_and_the_original_still_steps(beam_model, noise, how):
    """A shallow copy would share the Kalman filter with the original (stepping one moves the other), and the
    solver's workspace cannot be serialised: all three refuse, naming what to do, and leave the original as it
    was (its next command is a fresh controller's)."""
    ctrl, fresh = RHCController(beam_model, *noise), RHCController(beam_model, *noise)
    y = np.array([0.01, 0.0, 0.05, 0.0])
    ctrl.step(y), fresh.step(y)
    with pytest.raises(TypeError, match=r"an RHCController cannot be copied or pickled: .* build another from the "
                                        r"same arguments and hand it over with warm_start\(y, u\) or reset\(\)"):
        how(ctrl)
    assert ctrl.step(y) == fresh.step(y)


def test_the_heading_slack_is_reported_in_radians_of_heading(beam_model, noise):
    """``last_heading_slack`` (rad): with the heading far beyond a 1 deg limit and turning away, the largest
    excess of the plan's heading, simulated forward on the model (not read from the QP), over the tightened
    bounds; 0 (to the solver's tolerance) when the heading is well inside the limit."""
    from test_heading import drifting_state, predicted_heading

    ctrl = RHCController(beam_model, *noise, horizon=10, heading_limit=1 * DEG,
                         osqp_settings={"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True}, iteration_budget=20000)
    rng = np.random.default_rng(2)
    x0 = drifting_state(ctrl.model, rng, 20 * DEG, 1.0 * DEG)
    U = ctrl.solve(x0, 0.0)
    excess = float(np.max(np.abs(predicted_heading(ctrl.model, x0, U)) - ctrl.heading_bounds))
    assert excess > 5 * DEG
    assert ctrl.last_heading_slack == pytest.approx(excess, rel=1e-3)
    ctrl.solve(np.zeros(beam_model.n), 0.0)
    assert ctrl.last_heading_slack < 1e-9
