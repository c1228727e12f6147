"""One period of loop latency (rhc.studies.latency, ExperimentConfig.command_delay): the loop libcosim runs."""

from dataclasses import replace

import numpy as np
import pytest

from plant.scenarios import scenario
from rhc.interface import Telemetry
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.latency import OnePeriodLate


class _Counter:
    """A controller whose k-th step returns 0.01 (k + 1), with a hand-over command."""

    def __init__(self) -> None:
        self.u_prev, self.k = -0.05, 0

    def step(self, y) -> float:
        self.k += 1
        return 0.01 * self.k

    def reset(self, x0=None) -> None:
        self.u_prev, self.k = 0.02, 0

    @property
    def telemetry(self) -> Telemetry:
        return Telemetry("solved", self.k, 0.0, False, 0, {})


class _NoHandOver(_Counter):
    """A controller without a hand-over command (``u_prev``), like the comparators."""

    def __init__(self) -> None:
        self.k = 0

    def reset(self, x0=None) -> None:
        self.k = 0


def test_without_a_hand_over_command_the_one_in_flight_is_zero():
    late = OnePeriodLate(_NoHandOver())
    assert [late.step(None) for _ in range(2)] == [0.0, 0.01]
    late.reset()
    assert late.step(None) == 0.0


def test_the_late_controller_returns_each_command_one_step_later_starting_from_the_one_in_flight():
    late = OnePeriodLate(_Counter())
    assert [late.step(None) for _ in range(4)] == [-0.05, 0.01, 0.02, 0.03]
    assert late.telemetry.iterations == 4
    late.reset()
    assert [late.step(None) for _ in range(2)] == [0.02, 0.01]
    assert [OnePeriodLate(_Counter(), in_flight=0.1).step(None) for _ in range(1)] == [0.1]
    # A rudder amidships in flight is a command like any other, not "none given": the hand-over's -0.05 is not used.
    amidships = OnePeriodLate(_Counter(), in_flight=0.0)
    assert [amidships.step(None) for _ in range(2)] == [0.0, 0.01]


def test_a_reset_hands_its_state_to_the_controller_and_restarts_from_its_reset_command(beam_model, noise):
    """``reset(x0)`` resets the wrapped controller with that very state (the RHC's filter restarts from it),
    then the command in flight is the controller's reset ``u_prev``; an RHC wrapped and reset from a state
    plans as the same RHC reset from that state, one period later."""
    from rhc import RHCController

    model, (Q, R) = beam_model, noise
    x0 = np.zeros(model.n)
    x0[1], x0[3] = 0.05, 0.1  # the hull's roll rate and angle
    alone, late = RHCController(model, Q, R), OnePeriodLate(RHCController(model, Q, R))
    alone.reset(x0)
    late.reset(x0)
    y = model.C @ x0
    assert late.step(y) == alone.u_prev
    assert late.step(y) == alone.step(y) != 0.0


@pytest.fixture(scope="module")
def late_and_now():
    config = ExperimentConfig(scenario=scenario("A"), duration=30.0)
    return Realisation(replace(config, command_delay=1), 0), Realisation(config, 0)


def test_with_command_delay_1_the_loop_applies_the_rhc_of_the_previous_sample(late_and_now):
    """The commands the ship got are, one sample later, those of a fresh delay-aware RHC replayed on the run's
    own measurements; the first is the one in flight at the hand-over (the last open-loop command)."""
    late, _ = late_and_now
    ctrl = late.controller("rhc")
    assert ctrl.command_delay == 1
    res = late.run_controller(ctrl, "rhc", {"controller": "rhc"})
    replay = late.controller("rhc")
    first = replay.u_prev
    out = np.array([replay.step(y) for y in res.y])
    assert res.command[0] == first == float(np.clip(late.ident.command[-1], -late.config.u_max, late.config.u_max))
    np.testing.assert_array_equal(res.command[1:], out[:-1])


def test_the_open_loop_is_not_delayed_and_the_sea_is_the_same(late_and_now):
    late, now = late_and_now
    np.testing.assert_array_equal(late.ident.y, now.ident.y)
    np.testing.assert_array_equal(late.evaluate("open").roll, now.evaluate("open").roll)
    assert now.controller("rhc").command_delay == 0


@pytest.mark.parametrize("changes, match", [({"command_delay": 2}, "command_delay must be 0 or 1"),
                                            ({"command_delay": True}, "command_delay must be 0 or 1"),
                                            ({"command_delay": 1, "preview": "exact"}, "does not run with")])
def test_a_latency_the_study_cannot_run_is_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        ExperimentConfig(scenario=scenario("A"), **changes)
