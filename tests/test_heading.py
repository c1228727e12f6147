"""The heading-deviation output constraint (rhc.qp, RHCController(heading_limit=...)) and psi_ref.

References are independent of the controller's own QP: predicted headings come from simulating the model
forward, and the hard-constrained QP is solved from scratch by quadprog through qpsolvers.
"""

import math

import numpy as np
import pytest
import qpsolvers
from filterpy.kalman import KalmanFilter

from plant.units import DEG
from rhc import RHCController, constraints
from rhc.controller import HEADING_FLOOR
from rhc.qp import output_prediction

# Tight tolerances and a budget no solve reaches: the reference plans of the comparisons.
TIGHT = {"osqp_settings": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "check_termination": 1},
         "iteration_budget": 200000}
LIMIT = 5 * DEG
N = 10


def predicted_heading(model, x0, plan):
    """``psi_{k+1} .. psi_{k+N}`` by simulating ``x+ = A x + B u`` (independent of ``output_prediction``)."""
    x, out = np.array(x0, float), []
    for u in plan:
        x = model.A @ x + model.B[:, 0] * u
        out.append(model.C[3] @ x)
    return np.array(out)


def hard_reference(ctrl, x0, u_prev):
    """The hard-constrained QP (16) + ``|psi_{k+j}| <= z_j`` (the controller's tightened bounds) solved by
    quadprog, or None if infeasible."""
    L, W = constraints(ctrl.N, ctrl.u_max, ctrl.du_max, u_prev)
    O, G = output_prediction(ctrl.model.A, ctrl.model.B, ctrl.model.C[3], ctrl.N)
    z0 = O @ x0
    Lh = np.vstack([L, G, -G])
    z = ctrl.heading_bounds
    Wh = np.concatenate([W, z - z0, z + z0])
    sol = qpsolvers.solve_problem(qpsolvers.Problem(ctrl.H, ctrl.F @ x0, Lh, Wh), solver="quadprog")
    return sol.x if sol.found else None


def drifting_state(model, rng, psi, r):
    x0 = np.zeros(model.n)
    x0[model.index("psi")], x0[model.index("r")] = psi, r
    x0[model.index("phi") if "phi" in model.states else model.index("phi_c")] = rng.normal(0, 3 * DEG)
    x0[model.index("p") if "p" in model.states else model.index("p_c")] = rng.normal(0, 2 * DEG)
    return x0


def test_output_prediction_equals_simulation(beam_model):
    O, G = output_prediction(beam_model.A, beam_model.B, beam_model.C[3], N)
    rng = np.random.default_rng(0)
    x0, U = rng.normal(size=beam_model.n), rng.normal(size=N)
    np.testing.assert_allclose(O @ x0 + G @ U, predicted_heading(beam_model, x0, U), rtol=1e-12, atol=1e-14)


# DAQP solves the soft QP exactly; OSQP with its loop settings (eps 1e-6 on residuals) meets the plan to
# about 3e-4 rad (0.02 deg) on its later moves, and the applied first move to 2.5e-4 rad.
SOLVERS = [("daqp", 1e-7), ("osqp", 1e-3)]
# These QPs are solved cold, one state after another with no plan to start from; OSQP then needs more than its
# loop budget (warm-started in the loop it needs a few hundred iterations).
COLD = {"daqp": None, "osqp": 20000, "qpsolvers:quadprog": None}


@pytest.mark.parametrize("solver, tol", SOLVERS)
def test_soft_limit_is_inactive_when_it_does_not_bind(beam_model, noise, solver, tol):
    plain = RHCController(beam_model, *noise, horizon=N, **TIGHT)
    soft = RHCController(beam_model, *noise, horizon=N, heading_limit=LIMIT, solver=solver,
                         iteration_budget=COLD[solver])
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(20):
        x0 = drifting_state(beam_model, rng, rng.uniform(-2, 2) * DEG, rng.uniform(-0.2, 0.2) * DEG)
        u_prev = rng.uniform(-20, 20) * DEG
        U = plain.solve(x0, u_prev)
        if np.abs(predicted_heading(beam_model, x0, U)).max() > 0.8 * LIMIT:
            continue
        S = soft.solve(x0, u_prev)
        np.testing.assert_allclose(S, U, atol=tol)
        assert S[0] == pytest.approx(U[0], abs=tol / 4)
        assert soft.last_status == "solved" and soft.last_heading_slack < tol
        checked += 1
    assert checked >= 15


@pytest.mark.parametrize("solver, tol", SOLVERS)
def test_soft_limit_holds_exactly_when_the_hard_problem_is_feasible(beam_model, noise, solver, tol):
    plain = RHCController(beam_model, *noise, horizon=N, **TIGHT)
    soft = RHCController(beam_model, *noise, horizon=N, heading_limit=LIMIT, solver=solver,
                         iteration_budget=COLD[solver])
    rng = np.random.default_rng(2)
    binding = 0
    for _ in range(40):
        # Near the bound and turning outward: the unconstrained plan would cross it.
        x0 = drifting_state(beam_model, rng, rng.uniform(4.0, 4.9) * DEG, rng.uniform(0.2, 0.6) * DEG)
        u_prev = rng.uniform(-10, 10) * DEG
        ref = hard_reference(soft, x0, u_prev)
        free = np.abs(predicted_heading(beam_model, x0, plain.solve(x0, u_prev)))
        if ref is None or (free <= soft.heading_bounds).all():
            continue
        U = soft.solve(x0, u_prev)
        assert soft.last_status == "solved" and not soft.last_used_fallback
        np.testing.assert_allclose(U, ref, atol=tol)
        assert U[0] == pytest.approx(ref[0], abs=tol / 4)
        assert np.all(np.abs(predicted_heading(beam_model, x0, U)) <= soft.heading_bounds + tol)
        assert soft.last_heading_slack < tol
        binding += 1
    assert binding >= 5  # the instances really make the bound bind


@pytest.mark.parametrize("solver", ["osqp", "daqp", "qpsolvers:quadprog"])
def test_soft_limit_never_makes_the_qp_infeasible(beam_model, noise, solver):
    soft = RHCController(beam_model, *noise, horizon=N, heading_limit=LIMIT, solver=solver,
                         iteration_budget=COLD[solver])
    hard = RHCController(beam_model, *noise, horizon=N, heading_limit=LIMIT,
                         heading_constraint="hard", solver=solver, iteration_budget=COLD[solver])
    rng = np.random.default_rng(3)
    for _ in range(10):
        # Far beyond the bound and turning away: no rudder sequence brings the heading back within 2.5 s.
        x0 = drifting_state(beam_model, rng, rng.uniform(10, 40) * DEG, rng.uniform(0.5, 2.0) * DEG)
        u_prev = rng.uniform(-25, 25) * DEG
        assert hard_reference(soft, x0, u_prev) is None
        U = soft.solve(x0, u_prev)
        assert not soft.last_used_fallback, soft.last_status
        assert np.abs(U).max() <= soft.u_max and abs(U[0] - u_prev) <= soft.du_max
        excess = np.max(np.abs(predicted_heading(beam_model, x0, U)) - soft.heading_bounds)
        assert excess > 0 and soft.last_heading_slack == pytest.approx(excess, abs=2e-4)
        Uh = hard.solve(x0, u_prev)
        assert hard.last_used_fallback and hard.fault_counts["solver_not_solved"] >= 1
        assert np.abs(Uh).max() <= hard.u_max and abs(Uh[0] - u_prev) <= hard.du_max


def test_bound_is_tightened_by_the_heading_forecasts_standard_deviation(beam_model, noise):
    """``z_j = psi_max - kappa sigma_j``, with ``sigma_j`` from filterpy's Kalman filter run to its steady state
    and the model's ``j``-step forecast covariance (not the controller's DARE)."""
    ctrl = RHCController(beam_model, *noise, horizon=30, heading_limit=LIMIT, heading_margin=0.5)
    kf = KalmanFilter(dim_x=beam_model.n, dim_z=4)
    kf.F, kf.H, kf.Q, kf.R = beam_model.A, beam_model.C, noise[0], noise[1]
    kf.P = np.eye(beam_model.n)
    for _ in range(3000):
        kf.predict()
        kf.update(np.zeros(4))
    S, sigma = kf.P, []
    for _ in range(30):
        S = beam_model.A @ S @ beam_model.A.T + noise[0]
        sigma.append(math.sqrt(beam_model.C[3] @ S @ beam_model.C[3]))
    np.testing.assert_allclose(ctrl.heading_bounds, LIMIT - 0.5 * np.array(sigma), rtol=1e-6)
    assert np.all(np.diff(ctrl.heading_bounds) < 0)  # later forecasts are less certain
    untightened = RHCController(beam_model, *noise, horizon=30, heading_limit=LIMIT, heading_margin=0.0)
    np.testing.assert_array_equal(untightened.heading_bounds, LIMIT)
    floor = RHCController(beam_model, *noise, horizon=30, heading_limit=LIMIT, heading_margin=1e3)
    np.testing.assert_allclose(floor.heading_bounds, HEADING_FLOOR * LIMIT)
    assert RHCController(beam_model, *noise, horizon=30).heading_bounds is None
    # The documented defaults: kappa = 0.5 when none is given, the floor at 0.3 psi_max.
    default = RHCController(beam_model, *noise, horizon=30, heading_limit=LIMIT)
    assert default.heading_margin == 0.5 and HEADING_FLOOR == 0.3
    np.testing.assert_array_equal(default.heading_bounds, ctrl.heading_bounds)


def test_psi_ref_is_a_shift_of_the_heading_and_wraps(beam_model, noise):
    a = 30 * DEG
    ctrls = [RHCController(beam_model, *noise, horizon=N, heading_limit=LIMIT, solver="daqp") for _ in range(3)]
    x0 = np.zeros(beam_model.n)
    x0[beam_model.index("psi")] = a
    for ctrl, start in zip(ctrls, (x0, np.zeros(beam_model.n), x0), strict=True):
        ctrl.reset(start)  # each filter starts on its measured heading (else the gate rejects it)
    rng = np.random.default_rng(4)
    for _ in range(40):
        y = np.array([rng.normal(0, 2), rng.normal(0, 0.2), rng.normal(0, 3), a + rng.normal(0, 3)]) * DEG
        u1 = ctrls[0].step(y, psi_ref=a)
        u2 = ctrls[1].step(y - np.array([0, 0, 0, a]), psi_ref=0.0)
        u3 = ctrls[2].step(y, psi_ref=a - 2 * math.pi)  # the same course, one turn less
        assert u1 == pytest.approx(u2, abs=1e-9) and u1 == pytest.approx(u3, abs=1e-9)
    assert ctrls[0].psi_ref == a
    ctrls[0].reset()
    assert ctrls[0].psi_ref == 0.0


def test_follows_a_course_change(beam_model, noise):
    """After psi_ref jumps 10 deg to starboard the rudder turns the ship toward it (command of the right sign)."""
    ctrl = RHCController(beam_model, *noise, horizon=N)
    y = np.zeros(4)
    assert ctrl.step(y) == pytest.approx(0.0, abs=1e-6)
    u_right = ctrl.step(y, psi_ref=10 * DEG)
    O, G = output_prediction(beam_model.A, beam_model.B, beam_model.C[3], N)
    assert u_right != 0.0 and np.sign(u_right) == np.sign(G[-1, 0])  # the sign that increases psi


@pytest.mark.parametrize("kwargs, match", [
    ({"heading_limit": -1.0}, "heading_limit"),
    ({"heading_limit": 5.0}, "heading_limit = 5.0 rad looks like degrees"),
    ({"heading_limit": float("nan")}, "heading_limit"),
    ({"heading_limit": LIMIT, "heading_constraint": "medium"}, "heading_constraint"),
    ({"heading_limit": LIMIT, "heading_margin": -0.5}, "heading_margin"),
    ({"heading_limit": LIMIT, "heading_margin": float("inf")}, "heading_margin"),
])
def test_bad_heading_arguments(beam_model, noise, kwargs, match):
    with pytest.raises(ValueError, match=match):
        RHCController(beam_model, *noise, **kwargs)


def test_bad_psi_ref(beam_model, noise):
    ctrl = RHCController(beam_model, *noise)
    with pytest.raises(ValueError, match="psi_ref"):
        ctrl.step(np.zeros(4), psi_ref=float("nan"))
    with pytest.raises(TypeError, match="psi_ref"):
        ctrl.step(np.zeros(4), psi_ref="5")


@pytest.mark.parametrize("psi, ref", [(0.0, 3.5), (0.2, -3.4), (-3.0, 3.1), (1.0, 1.0 + 7.0)])
def test_the_deviation_is_wrapped_into_minus_pi_pi_in_any_turn(beam_model, noise, psi, ref):
    """psi - psi_ref, in either turn and below -pi too, acts as its wrap into [-pi, pi) (computed here as the
    angle of exp(i d)): the same plan as a state whose heading is that wrapped deviation with psi_ref = 0, and
    the same for psi_ref shifted by whole turns."""
    d = float(np.angle(np.exp(1j * (psi - ref))))
    rng = np.random.default_rng(4)
    x0 = drifting_state(beam_model, rng, psi, 0.1 * DEG)
    wrapped = x0.copy()
    wrapped[beam_model.index("psi")] = d
    reference = RHCController(beam_model, *noise, horizon=N, solver="daqp").solve(wrapped, 0.0)
    assert np.abs(reference).max() > 1 * DEG  # the deviation steers: a wrong wrap would steer otherwise
    for turns in (-2, -1, 0, 1, 2):
        ctrl = RHCController(beam_model, *noise, horizon=N, solver="daqp")
        ctrl.psi_ref = ref + 2 * math.pi * turns
        np.testing.assert_allclose(ctrl.solve(x0, 0.0), reference, atol=1e-9)


def test_auto_solver_is_daqp_with_a_heading_limit_and_osqp_without(beam_model, noise):
    assert RHCController(beam_model, *noise).solver == "osqp"
    assert RHCController(beam_model, *noise, heading_limit=LIMIT).solver == "daqp"
