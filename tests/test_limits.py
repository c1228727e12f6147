"""The clairvoyant bound (limits issue): the QP against an independent dense solution, and bound >= controllers."""

from dataclasses import replace

import numpy as np
import pytest
import qpsolvers

from plant import seakeeping as sk
from rhc.experiment import ExperimentConfig, Realisation
from rhc.limits import RHO, ClairvoyantBound, _simulate_linear, servo_model


@pytest.fixture(scope="module")
def short_realisation():
    return Realisation(replace(ExperimentConfig(), duration=10.0, identification_time=60.0), 3)


def test_linear_plan_equals_an_independent_dense_qp(short_realisation):
    real = short_realisation
    cfg = real.config
    bound = ClairvoyantBound(real)
    plan = bound.solve(iterations=0).commands
    # Independent assembly: G column by column from the linear model's response to each held command.
    A, B, E = servo_model(cfg.vessel, cfg.rudder, cfg.scenario.speed, 0.1, cfg.dt)
    sub, n = 5, 40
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
    assert np.abs(plan - ref).max() < 1e-6
    assert np.sum(np.abs(np.diff(np.concatenate(([c_prev], ref)))) > cfg.rate * cfg.Ts - 1e-9) > 0  # rate binds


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
