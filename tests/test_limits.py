"""The clairvoyant bound (limits issue): the QP against an independent dense solution, and bound >= controllers."""

import math
from dataclasses import replace

import numpy as np
import pytest
import qpsolvers

from plant import seakeeping as sk
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.limits import RHO, ClairvoyantBound, _simulate_linear, servo_model


@pytest.fixture(scope="module")
def short_realisation():
    return Realisation(replace(ExperimentConfig(), duration=10.0, identification_time=60.0), 3)


@pytest.mark.parametrize("seed, first_move", [(3, -1.0), (11, 1.0)])
def test_linear_plan_equals_an_independent_dense_qp(short_realisation, seed, first_move):
    """The bound's plan is the dense QP's (quadprog), whose first move from the hand-over command ``c_prev``
    binds at the rate limit: downward in realisation 3, upward in realisation 11 (from -1.65 deg)."""
    real = short_realisation if seed == 3 else Realisation(short_realisation.config, seed)
    cfg = real.config
    bound = ClairvoyantBound(real)
    plan = bound.solve(iterations=0).commands
    # Independent assembly: G column by column from the linear model's response to each held command.
    A, B, E = servo_model(cfg.vessel, cfg.rudder, cfg.scenario.speed, 0.1, cfg.dt)
    sub, n = round(cfg.Ts / cfg.dt), round(cfg.duration / cfg.Ts)
    ng = n * sub
    t = cfg.identification_time + cfg.dt * np.arange(ng)
    loads = np.column_stack(real.sim.loads.forces(t))
    x0 = np.concatenate([real.x_id[1:6], [real.d_id]])
    phi_free = _simulate_linear(A, B, E, x0, np.zeros(ng), loads)
    G = np.column_stack([_simulate_linear(A, B, E, np.zeros(6), np.repeat(np.eye(n)[i], sub), np.zeros((ng, 3)))
                         for i in range(n)])
    m = ng + 1
    P = 2 * (G.T @ G / m + RHO / n * np.eye(n))
    q = 2 * G.T @ phi_free / m
    D = np.eye(n) - np.eye(n, k=-1)
    c_prev = float(np.clip(real.ident.command[-1], -cfg.u_max, cfg.u_max))
    rate = np.full(n, cfg.rate * cfg.Ts)
    h_rate_hi, h_rate_lo = rate.copy(), rate.copy()
    h_rate_hi[0] += c_prev
    h_rate_lo[0] -= c_prev
    Gin = np.vstack([np.eye(n), -np.eye(n), D, -D])
    h = np.concatenate([np.full(n, cfg.u_max), np.full(n, cfg.u_max), h_rate_hi, h_rate_lo])
    ref = qpsolvers.solve_qp(P, q, Gin, h, solver="quadprog")
    # The last commands barely move the roll on the grid (weakly determined): OSQP's eps 1e-7 leaves them
    # 2e-5 rad off, the objective to 2e-7 of its value.
    assert np.abs(plan - ref).max() < 1e-4
    cost = lambda c: 0.5 * c @ P @ c + q @ c  # noqa: E731
    assert cost(plan) == pytest.approx(cost(ref), rel=1e-6)
    assert np.sum(np.abs(np.diff(np.concatenate(([c_prev], ref)))) > cfg.rate * cfg.Ts - 1e-9) > 0  # rate binds
    assert (ref[0] - c_prev) / (cfg.rate * cfg.Ts) == pytest.approx(first_move, abs=1e-6)
    assert abs(c_prev) > 1e-3 and (plan[0] - c_prev) / (cfg.rate * cfg.Ts) == pytest.approx(first_move, abs=1e-6)


@pytest.mark.parametrize("seed", [0, 1])
def test_bound_is_above_every_controller_and_replays_exactly(seed):
    real = Realisation(replace(ExperimentConfig(), duration=60.0), seed)
    res = ClairvoyantBound(real).solve(iterations=3)
    cfg = real.config
    assert sk.bound_violations(res.commands, cfg.u_max, cfg.rate * cfg.Ts, float(real.ident.command[-1])) == 0
    replay = ClairvoyantBound(real).play(res.commands)
    assert sk.rms(replay.roll) == res.roll_rms
    # Refinement only accepts steps that lower the simulated cost.
    assert all(b < a for a, b in zip(res.cost_history, res.cost_history[1:], strict=False))
    for name in ("rhc", "cheap", "notch", "double-notch"):
        real.evaluate(name)
        assert real.measures(name).roll_rms_reduction_pct < res.reduction_pct, name


def test_relaxed_bounds_reach_further(short_realisation):
    both = ClairvoyantBound(short_realisation).solve(iterations=0)
    none = ClairvoyantBound(short_realisation, "none").solve(iterations=0)
    assert none.linear_reduction_pct >= both.linear_reduction_pct - 1e-6
    with pytest.raises(ValueError, match="variant"):
        ClairvoyantBound(short_realisation, "angle")


def test_preview_model_predicts_the_hull_driven_by_the_previewed_loads():
    """The shift register feeds the hull exactly the previewed loads, one sample after another, then none."""
    from plant import NavalVessel, Rudder
    from rhc.model import ship_model
    from rhc.studies.oracles import preview_model

    N = 4
    model = preview_model(NavalVessel(), Rudder(), 7.717, N)
    rng = np.random.default_rng(0)
    hull, loads, u = rng.normal(size=5) * 0.1, rng.normal(size=(N, 3)) * 0.05, rng.normal(size=N + 2) * 0.1
    x = np.concatenate([hull, loads.ravel()])
    # Independent: the ZOH hull with the three load columns, loads held over each sample, zero after N.
    from plant.hulls.linearize import linear_matrices, load_matrix
    from rhc.model import discretize

    A, B = linear_matrices(NavalVessel(), Rudder(), 7.717)
    Ad, BE = discretize(A, np.hstack([B, load_matrix(NavalVessel()) * NavalVessel().restoring]), 0.25)
    np.testing.assert_allclose(ship_model(NavalVessel(), Rudder(), 7.717)[0], Ad)
    h = hull.copy()
    for j in range(N + 2):
        w = loads[j] if j < N else np.zeros(3)
        h = Ad @ h + BE[:, 0] * u[j] + BE[:, 1:] @ w
        x = model.A @ x + model.B[:, 0] * u[j]
        np.testing.assert_allclose(x[:5], h, rtol=1e-10, atol=1e-12)


def test_oracles_stay_within_bounds_and_order_as_knowledge_grows():
    from threadpoolctl import threadpool_limits

    from rhc.studies.oracles import PreviewRHC, TrueStateRHC

    # One BLAS thread, the engines' execution model: OSQP's iteration counts, and so the budget's stops, follow
    # the rounding of the products, which a multi-threaded BLAS (or OPENBLAS_NUM_THREADS) would change.
    with threadpool_limits(1):
        real = Realisation(replace(ExperimentConfig(), duration=60.0), 0)
        real.evaluate("rhc")
        cfg = real.config
        out = {}
        for label, oracle in (("true", TrueStateRHC(real)), ("preview", PreviewRHC(real, 20))):
            real.run_controller(oracle, label, {"controller": "rhc"}, oracle.observe)
            m = real.measures(label)
            # Within both bounds always; the step's iteration budget may stop a few solves (0.4-0.8 % of the
            # naval vessel's steps in case A over 20 x 300 s; up to 3.3 % of this 60 s record), each answered
            # by the shifted previous plan.
            assert m.bound_violations == 0 and m.fallbacks <= 0.05 * real.results[label].command.size
            out[label] = m.roll_rms_reduction_pct
    # Exact preview of the loads is worth more than the true state alone, which is worth more than the filter.
    assert out["preview"] > out["true"] > real.measures("rhc").roll_rms_reduction_pct
    assert cfg.disturbance == "load"


def test_the_cheap_control_limit_is_a_variance_ratio_read_as_an_rms_reduction():
    """Eq. 5.8 bounds the roll *variance* ratio; the RMS reduction it allows is ``100 (1 - sqrt(ratio))``:
    case A's ratio 0.0027 is 94.8 % (what ``rrs`` prints), not 99.7 %."""
    from rhc.studies.experiment import cheap_control_bound
    from rhc.studies.runner import scenario_bound

    cfg = ExperimentConfig()
    ratio = cheap_control_bound(cfg)
    assert ratio == pytest.approx(0.0027, abs=0.0002)
    assert scenario_bound("A", cfg) == pytest.approx(100 * (1 - ratio**0.5), rel=1e-12)
    assert scenario_bound("A", cfg) == pytest.approx(94.8, abs=0.05)


def test_a_plan_plays_its_commands_then_holds_the_last():
    """``Plan`` gives its commands in order, then holds the last one for as long as it is stepped; ``reset``
    starts it again."""
    from rhc.studies.limits import Plan

    plan = Plan([0.1, -0.2, 0.3])
    assert [plan.step(None) for _ in range(6)] == [0.1, -0.2, 0.3, 0.3, 0.3, 0.3]
    plan.reset()
    assert plan.step(None) == 0.1


def test_without_a_servo_the_model_is_the_hull_discretised_with_the_rudder_following_the_command():
    """``servo_model(..., 0, dt)``: the 5-state hull of ``lateral_model`` discretised by scipy's zero-order hold,
    a sixth state that is the held command, and loads that act on the hull only."""
    from scipy.signal import cont2discrete

    from plant import NavalVessel, Rudder
    from plant.hulls.linearize import lateral_model

    vessel, rudder, speed, dt = NavalVessel(), Rudder(), 7.717, 0.125
    A5, B5, E5 = lateral_model(vessel, rudder, speed)
    Ad, BEd, *_ = cont2discrete((A5, np.hstack([B5, E5]), np.eye(5), np.zeros((5, 4))), dt, method="zoh")
    A, B, E = servo_model(vessel, rudder, speed, 0.0, dt)
    assert A.shape == (6, 6) and B.shape == (6, 1) and E.shape == (6, 3)
    np.testing.assert_allclose(A[:5, :5], Ad, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B[:5], BEd[:, :1], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(E[:5], BEd[:, 1:], rtol=1e-12, atol=1e-300)
    assert np.all(A[5] == 0) and np.all(A[:, 5] == 0) and B[5, 0] == 1.0 and np.all(E[5] == 0)


def test_the_cost_is_the_mean_square_roll_plus_rho_times_the_mean_square_command(short_realisation):
    bound = ClairvoyantBound(short_realisation, rho=0.5)
    assert bound.cost([0.1, -0.3], [0.2, -0.4, 0.1]) == pytest.approx(0.05 + 0.5 * 0.07, rel=1e-14)


@pytest.mark.parametrize("variant, angle, rate", [("rate", np.pi / 2, None), ("magnitude", None, 1000.0),
                                                   ("none", np.pi / 2, 1000.0)])
def test_a_relaxed_bound_is_90_deg_and_1000_rad_s_in_the_plan_and_the_machinery(short_realisation, variant,
                                                                               angle, rate):
    """The documented relaxed bounds (``RELAXED_ANGLE``, ``RELAXED_RATE``: an angle and a rate that never bind),
    in the QP's bounds and in the steering machinery that plays the plan."""
    cfg = short_realisation.config
    bound = ClairvoyantBound(short_realisation, variant)
    assert bound.u_max == (angle if angle is not None else cfg.u_max)
    assert bound.rate == (rate if rate is not None else cfg.rate)
    assert bound.sim.machinery["max_angle"] == bound.u_max and bound.sim.machinery["max_rate"] == bound.rate


def test_the_trust_region_is_the_plan_plus_minus_the_radius_within_the_rudder_bounds(short_realisation):
    bound = ClairvoyantBound(short_realisation)
    center = np.linspace(-bound.u_max, bound.u_max, bound.n)
    lo, hi = bound._bounds(center, 0.05)
    n = bound.n
    np.testing.assert_array_equal(lo[:n], np.maximum(center - 0.05, -bound.u_max))
    np.testing.assert_array_equal(hi[:n], np.minimum(center + 0.05, bound.u_max))
    assert hi[0] == -bound.u_max + 0.05 and lo[n - 1] == bound.u_max - 0.05


@pytest.mark.parametrize("kwargs, match", [({"radius": 0.0}, "radius must be positive"),
                                           ({"radius": -0.5}, "radius must be positive"),
                                           ({"radius": math.inf}, "radius must be positive"),
                                           ({"iterations": -1}, "iterations must be")])
def test_a_trust_radius_or_iteration_count_that_means_nothing_is_refused(short_realisation, kwargs, match):
    with pytest.raises(ValueError, match=match):
        ClairvoyantBound(short_realisation).solve(**kwargs)


@pytest.mark.parametrize("rho", [0.0, -1e-3, math.nan])
def test_a_command_weight_that_is_not_positive_is_refused(short_realisation, rho):
    with pytest.raises(ValueError, match="rho must be positive"):
        ClairvoyantBound(short_realisation, rho=rho)


def test_a_refinement_that_rolls_more_is_refused_and_the_radius_halved(short_realisation):
    """A trial whose simulated roll is worse (here: the first trial's record spoiled) is not kept; the next
    trial is solved within half the radius (0.05 rad by default, so 0.025) of the kept plan."""
    seen = []

    class Spoiled(ClairvoyantBound):
        calls = 0

        def play(self, c):
            res = super().play(c)
            self.calls += 1
            if self.calls == 2:  # the first refinement's trial
                res.state = res.state.copy()
                res.state[:, 4] *= 3.0
            return res

        def _solve(self, q, lo, hi, warm=None):
            seen.append((None if warm is None else warm.copy(), hi[:self.n] - (warm if warm is not None else 0)))
            return super()._solve(q, lo, hi, warm)

    linear = ClairvoyantBound(short_realisation).solve(iterations=0)
    bound = Spoiled(short_realisation)
    result = bound.solve(iterations=2)
    assert len(result.cost_history) == 2 and result.cost_history[1] < result.cost_history[0]
    assert result.cost_history[0] == pytest.approx(linear.cost_history[0], rel=1e-12)
    first, second = seen[1], seen[2]  # after the linear solve: the spoiled trial, then the halved one
    np.testing.assert_array_equal(first[0], second[0])  # the same kept plan as centre
    inside = np.abs(first[0]) < bound.u_max - 0.1
    np.testing.assert_allclose(first[1][inside], 0.05, rtol=1e-12)
    np.testing.assert_allclose(second[1][inside], 0.025, rtol=1e-12)


@pytest.mark.parametrize("dt", [0.125, 0.05])
def test_the_preview_oracle_holds_each_samples_mean_load(dt):
    """``PreviewRHC.held[k]``: the wave loads over sample ``k`` (from the identification's end), as their mean
    over the period: against a 64-point midpoint quadrature of ``loads.forces`` over ``[t_k, t_k + Ts]``,
    within 5e-3 of the loads' RMS (the two-point midpoint rule's error, (w dt)^2 / 24, is up to 2e-3 of it for
    this sea's encounter frequencies; sampling at the integration steps' starts is several times further off);
    with the default integration step and with 0.05 s, five to a period (0.25 / 0.05 is 5 only when rounded:
    in floating point it is 4.999...)."""
    from rhc.studies.oracles import PreviewRHC

    real = Realisation(replace(ExperimentConfig(), duration=20.0, dt=dt), 0)
    oracle = PreviewRHC(real, 10)
    cfg, loads = real.config, real.sim.loads
    k = np.arange(oracle.held.shape[0])
    fine = cfg.identification + cfg.Ts * (k[:, None] + (np.arange(64) + 0.5) / 64)
    mean = np.stack([np.mean(np.column_stack(loads.forces(row)), axis=0) for row in fine]) / cfg.vessel.restoring
    scale = np.sqrt(np.mean(mean**2, axis=0))
    assert np.all(np.abs(oracle.held - mean) <= 5e-3 * scale)


def test_an_oracle_takes_the_applied_command_as_given_within_the_rudder_limit():
    """``step(y, u_prev)``: the QP starts from the command actually applied, clipped to the rudder's limit on
    either side: the command is the QP's own from that start, at the true state."""
    from rhc.studies.oracles import TrueStateRHC

    real = Realisation(replace(ExperimentConfig(), duration=10.0), 0)
    oracle = TrueStateRHC(real)
    u_max = oracle.ctrl.u_max
    for given, start in ((-0.1, -0.1), (-2 * u_max, -u_max), (2 * u_max, u_max)):
        state = oracle.state()
        expected = float(oracle.ctrl.solve(state, start)[0])
        assert oracle.step(None, given) == pytest.approx(expected, abs=1e-4)  # OSQP, warm-started: to its tolerance
        assert abs(expected - start) <= oracle.ctrl.du_max * 1.0001
