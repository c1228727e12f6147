"""Re-identification with the loop closed (rhc.adaptive) and the changing sea it answers (plant.sea.wave_loads)."""

import copy
import math
import pickle
from dataclasses import replace

import numpy as np
import pytest

from estimation import LoadFilterEstimator
from plant.scenarios import scenario
from rhc import RHCController
from rhc.adaptive import ReidentifyingRHC
from rhc.studies.experiment import ExperimentConfig, Realisation


def test_no_false_switch_in_half_an_hour_of_steady_beam_seas():
    real = Realisation(ExperimentConfig(duration=1800.0, reidentify=True), 7)
    ctrl = real.controller("rhc")
    res = real.run_controller(ctrl, "rhc", {"controller": "rhc"})
    assert isinstance(ctrl, ReidentifyingRHC) and ctrl.steps == 7200
    assert ctrl.switch_times == [] and math.isfinite(ctrl.last_mismatch)
    # No fallback but the iteration budget's (OSQP stops about 0.7 % of case-A steps at it: a shifted plan).
    assert real.measures("rhc").reidentifications == 0 and res.fallbacks == res.faults["budget_exceeded"] < 72


def test_switches_after_a_sea_change_within_both_bounds_and_without_fallback():
    cfg = ExperimentConfig(duration=300.0, change_to=scenario("C"), change_at=150.0, reidentify=True)
    real = Realisation(cfg, 0)
    real.evaluate("open")
    ctrl = real.controller("rhc")
    first = ctrl.controller
    res = real.run_controller(ctrl, "rhc", {"controller": "rhc"})
    m = real.measures("rhc")
    assert ctrl.controller is not first and m.reidentifications >= 1
    # The controller switched to keeps every setting but the model: bounds, horizon, weights, solver, budgets.
    new = ctrl.controller
    for name in ("u_max", "du_max", "N", "weights", "solver", "heading_limit", "heading_constraint",
                 "heading_margin", "iteration_budget", "time_budget", "command_delay", "osqp_settings"):
        assert getattr(new, name) == getattr(first, name), name
    np.testing.assert_array_equal(new.measurement_noise, first.measurement_noise)
    assert 0 < m.reidentification_time <= 90.0
    assert m.bound_violations == 0 and res.fallbacks == res.faults["budget_exceeded"]
    # The switching step: the first command of the new controller, bumpless.
    k = int(round(ctrl.switch_times[0] / cfg.Ts))
    du = np.diff(res.command[k - 1:k + 1])
    assert abs(du[0]) <= cfg.rate * cfg.Ts and abs(res.command[k]) <= cfg.u_max
    assert res.status[k] != "fallback"
    # The new model is the one identified on the record, and the sea it shows is C's (a rougher sea).
    assert ctrl.estimator is not real.estimator()
    assert ctrl.estimator.process_noise_covariance()[0, 0] > real.estimator().process_noise_covariance()[0, 0]


def test_the_record_keeps_an_overridden_previous_command():
    real = Realisation(replace(ExperimentConfig(), identification_time=120.0, duration=30.0), 1)
    ctrl = ReidentifyingRHC(real.controller("rhc"), real.estimator())
    y = real.ident.y
    ctrl.step(y[0])
    ctrl.step(y[1], u_prev=1.0)  # an override beyond 25 deg: the machinery held 25 deg
    assert ctrl._u[0] == pytest.approx(ctrl.controller.u_max)


@pytest.mark.parametrize("kwargs, match", [
    ({"window": 10.0}, "window"), ({"every": 0.0}, "every"), ({"peak_shift": 0.0}, "peak_shift"),
    ({"variance_ratio": 1.0}, "variance_ratio"), ({"confirm": 0}, "confirm"),
])
def test_bad_arguments_name_the_argument(kwargs, match):
    real = Realisation(replace(ExperimentConfig(), identification_time=120.0, duration=30.0), 1)
    with pytest.raises(ValueError, match=match):
        ReidentifyingRHC(real.controller("rhc"), real.estimator(), **kwargs)


def test_needs_the_load_model_and_a_fitted_estimator():
    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    real = Realisation(replace(cfg, disturbance="slides"), 1)
    with pytest.raises(ValueError, match="load-disturbance model"):
        ReidentifyingRHC(real.controller("rhc"), real.load_estimator())
    load = Realisation(cfg, 1)
    est = load.estimator()
    unfitted = LoadFilterEstimator(est.Ac, est.Bc, est.Ec, est.R)
    with pytest.raises(TypeError, match="fitted"):
        ReidentifyingRHC(load.controller("rhc"), unfitted)
    with pytest.raises(ValueError, match="reidentify needs the load"):
        replace(cfg, disturbance="slides", reidentify=True)
    with pytest.raises(ValueError, match="keeps the ship's speed"):
        replace(cfg, change_to=replace(scenario("C"), speed=5.0), change_at=10.0)
    with pytest.raises(ValueError, match="go together"):
        replace(cfg, change_to=scenario("C"))


def test_the_windows_follow_the_hull_s_roll_period():
    """The documented defaults: a record of 16 roll periods to 10 s (at least 30 s), a check every roll period
    to 5 s and a warm-up of 11 periods to 10 s (at least 10 s, at most the record): the naval vessel's 5.49 s
    gives 87.8 -> 90 s, 5.49 -> 5 s and 60.4 -> 60 s; the container ship's 28.96 s gives 463 -> 460 s, 29 -> 30 s
    and 319 -> 320 s. Given windows are kept, and the warm-up never exceeds the record."""
    from plant.hulls.container import ContainerShip

    for vessel, sc, want in ((None, None, (90.0, 5.0, 60.0)),
                             (ContainerShip(), "S1", (460.0, 30.0, 320.0))):
        cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
        if vessel is not None:
            cfg = replace(cfg, vessel=vessel, rudder=None, scenario=scenario(sc))
        real = Realisation(cfg, 1)
        ctrl, est = real.controller("rhc"), real.estimator()
        period = ctrl.model.roll_period
        assert period == pytest.approx(5.49 if vessel is None else 28.96, abs=0.01)
        r = ReidentifyingRHC(ctrl, est)
        window, every, warm = want
        assert (r.window_steps, r.every_steps, r.warm_up) == (window / 0.25, every / 0.25, warm)
        given = ReidentifyingRHC(ctrl, est, window=40.0, every=2.0)
        assert (given.window_steps, given.every_steps, given.warm_up) == (160, 8, min(40.0, warm))


def test_a_switch_needs_confirm_consecutive_mismatches_and_keeps_the_course():
    """With ``confirm=2`` a check that finds no mismatch (s <= 1) between two that do resets the count, so the
    sequence 1.5, 0.5, 1.5 does not switch and a second 1.5 does; the controller switched to keeps the
    previous one's course ``psi_ref`` and last command. The checks' outcomes are handed in directly."""
    from concurrent.futures import Future

    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    real, spare = Realisation(cfg, 1), Realisation(cfg, 1)
    est = real.estimator()
    r = ReidentifyingRHC(real.controller("rhc"), est, confirm=2)
    for _ in range(8):
        r.step(np.array([0.002, 0.0, 0.01, 0.3]), psi_ref=0.3)
    old = r.controller
    new_ctrl = spare.controller("rhc")
    assert new_ctrl is not old and new_ctrl.psi_ref != 0.3

    warm = (new_ctrl, spare.ident.y[-40:], spare.ident.command[-40:])

    def check(s):
        f = Future()
        f.set_result((s, est, est, warm))
        r._apply(f, 2)
        return r._over

    assert [check(s) for s in (1.5, 0.5, 1.5)] == [1, 0, 1]
    assert r.switch_times == [] and r.controller is old
    check(1.5)
    assert r.controller is new_ctrl and len(r.switch_times) == 1 and r._over == 0
    assert new_ctrl.psi_ref == 0.3 and new_ctrl.u_prev == old.u_prev
    # Its filter was warmed on the 40 rows of the checked record and the 2 steps after it, as a filter run over
    # them from its reset is (so its gate is open from its first step), with its counters cleared.
    fresh = RHCController(new_ctrl.model, new_ctrl.process_noise, new_ctrl.measurement_noise).kalman
    y_all = np.vstack([warm[1], np.array(r._y)[-2:]])
    fresh.run(y_all, np.concatenate([warm[2], np.array(r._u)[-2:]]))
    assert np.array_equal(new_ctrl.kalman.x, fresh.x) and new_ctrl.kalman._since_reset == 42
    assert sum(new_ctrl.fault_counts.values()) == 0 and new_ctrl.steps == 0


def test_telemetry_counts_the_fallbacks_and_faults_of_every_model_since_reset():
    """Across two switches the telemetry's fallback and fault counts are the sums over the three controllers
    run (2 + 3 + 4 fallbacks; 1 + 5 + 7 budget faults), counted by hand; ``reset`` starts them again."""
    from concurrent.futures import Future

    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    reals = [Realisation(cfg, 1) for _ in range(3)]
    est = reals[0].estimator()
    r = ReidentifyingRHC(reals[0].controller("rhc"), est, confirm=1)
    ctrls = [r.controller] + [real.controller("rhc") for real in reals[1:]]
    for _ in range(8):
        r.step(np.array([0.002, 0.0, 0.01, 0.3]))
    for k, (fallbacks, budget) in enumerate(((2, 1), (3, 5), (4, 7))):
        # What the controller in use counted while it ran (a switch resets the next one's counts).
        assert r.controller is ctrls[k]
        r.controller.fallback_count = fallbacks
        r.controller._faults["budget_exceeded"] = budget
        if k < 2:
            f = Future()
            warm = (ctrls[k + 1], reals[k + 1].ident.y[-40:], reals[k + 1].ident.command[-40:])
            f.set_result((1.5, est, est, warm))
            r._apply(f, 2)
    t = r.telemetry
    assert t.fallback_count == 2 + 3 + 4
    assert t.fault_counts["budget_exceeded"] == 1 + 5 + 7
    r.reset()
    assert r.telemetry.fallback_count == 0 and r.telemetry.fault_counts["budget_exceeded"] == 0


def test_a_check_is_applied_four_steps_after_it_was_started_and_catches_up_those_steps():
    """A check starts when the record is full on a multiple of ``every``; APPLY_AFTER = 4 steps later its
    outcome is applied, and the new filter then catches up the 4 steps that followed the checked record."""
    from rhc.adaptive import APPLY_AFTER

    assert APPLY_AFTER == 4
    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    real = Realisation(cfg, 1)
    r = ReidentifyingRHC(real.controller("rhc"), real.estimator(), window=30.0, every=5.0)
    applied = []
    r._apply = lambda future, since: applied.append((r.steps, since))
    for y in real.ident.y[:130]:
        r.step(y)
    # The record of 120 steps is full at step 120 (a multiple of 20 steps): applied at 124, 4 steps caught up.
    assert applied == [(124, 4)]


def test_a_confirmed_mismatch_switches_once_a_model_is_there():
    """confirm = 1: a mismatch whose refit was unstable (no controller) leaves the count at 1; the next
    mismatch with a controller switches, the count being past ``confirm``."""
    from concurrent.futures import Future

    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    real, spare = Realisation(cfg, 1), Realisation(cfg, 1)
    est = real.estimator()
    r = ReidentifyingRHC(real.controller("rhc"), est, confirm=1)
    for _ in range(8):
        r.step(np.array([0.002, 0.0, 0.01, 0.3]))
    new_ctrl = spare.controller("rhc")
    for ctrl in (None, new_ctrl):
        f = Future()
        warm = None if ctrl is None else (ctrl, spare.ident.y[-40:], spare.ident.command[-40:])
        f.set_result((1.5, est, None if ctrl is None else est, warm))
        r._apply(f, 2)
    assert r.controller is new_ctrl and len(r.switch_times) == 1


def test_a_check_builds_the_model_to_switch_to_only_when_it_completes_confirm_mismatches():
    """``_evaluate`` with the mismatch handed in: with ``confirm = 2`` a mismatch (s > 1, a stable fit) after
    none before builds nothing, after one it builds the model and its controller, warmed on the record's last
    ``warm_up`` s; no mismatch (s <= 1) builds nothing however many came before."""
    cfg = replace(ExperimentConfig(), identification_time=120.0, duration=30.0)
    real = Realisation(cfg, 1)
    est = real.estimator()
    r = ReidentifyingRHC(real.controller("rhc"), est, confirm=2)
    y, u = real.ident.y, real.ident.command
    for s, over, builds in ((2.0, 0, False), (2.0, 1, True), (0.5, 1, False), (0.5, 5, False)):
        r.mismatch = lambda y, u, s=s: (s, est)
        got_s, new, model, warm = r._evaluate(y, u, over)
        assert (got_s, new) == (s, est) and (model is not None) == builds and (warm is not None) == builds
    r.mismatch = lambda y, u: (2.0, est)
    _, _, model, (ctrl, y_warm, u_warm) = r._evaluate(y, u, 1)
    n = int(round(r.warm_up / cfg.Ts))
    assert model.is_stable and isinstance(ctrl, RHCController) and ctrl is not r.controller
    np.testing.assert_array_equal(y_warm, y[-n:])
    np.testing.assert_array_equal(u_warm, u[-n:])


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy, pickle.dumps])
def test_a_reidentifying_controller_is_not_copied_or_pickled(how):
    """A copy would share its controller (and that one's filter and solver) with the original."""
    real = Realisation(replace(ExperimentConfig(), identification_time=120.0, duration=30.0), 1)
    ctrl = ReidentifyingRHC(real.controller("rhc"), real.estimator())
    with pytest.raises(TypeError, match="a ReidentifyingRHC cannot be copied or pickled: a copy would share its "
                                        "controller with the original"):
        how(ctrl)
