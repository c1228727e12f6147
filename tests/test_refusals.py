"""Every refusal at a public boundary, exercised: the call that must be refused is, with the message naming the
argument and the reason (the docstrings' and the check's own words), and a value on a documented boundary that
must be accepted is accepted."""

import math
from dataclasses import dataclass, replace

import control
import numpy as np
import pytest

from estimation import AugmentedKalmanFilter
from estimation.shaping_filter import ShapingFilterEstimator
from plant.hulls import LinearHull
from plant.hulls.container import ContainerRudder
from plant.rudder import Rudder, RudderMachinery
from plant.scenarios import scenario
from plant.sea.seaway import SeaState, WaveRealisation
from plant.sea.spectra import jonswap_spectrum
from plant.seakeeping import cheap_control_variance_ratio, fit_shaping_filter
from plant.sensors.motion import FaultySensors
from rhc.autopilot import CourseAutopilot
from rhc.comparators import double_notch, thesis_design
from rhc.model import check_disturbance, discretize
from rhc.studies.engine import check_scheduler
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.operability import check_grid, run_operability
from rhc.studies.runner import run_study

A = scenario("A")
B_AT_A = scenario("B")
PLANT = control.tf([-0.1, 0.05], [1.0, 0.3, 1.3])
I2 = np.eye(2)


def _config(**given):
    return replace(ExperimentConfig(), **given)


def _kf(**given):
    return AugmentedKalmanFilter(np.eye(2) * 0.9, np.ones((2, 1)), np.eye(2), I2 * 1e-3, I2 * 1e-2, **given)


REFUSED = [
    # rhc.studies.experiment.ExperimentConfig
    (lambda: ExperimentConfig(scenario="A"), TypeError, r"scenario must be a plant.scenarios.Scenario"),
    (lambda: _config(rudder=ContainerRudder()), ValueError, r"rudder is a ContainerRudder, not a rudder of the naval"),
    (lambda: _config(rudder_limits=(0.4,)), ValueError, r"rudder_limits must be \(max angle rad, max rate rad/s\)"),
    (lambda: _config(rudder_limits=(math.pi / 2, 0.3)), ValueError, r"rudder_limits\[0\] = 1.57\d* rad is not below"),
    (lambda: _config(model_servo="yes"), ValueError, r"model_servo must be True, False or 'auto', got 'yes'"),
    (lambda: _config(servo=-0.1), ValueError, r"servo must be a time constant >= 0 in s, got -0.1"),
    (lambda: _config(heading_limit=0.0), ValueError, r"heading_limit must be in \(0, pi/2\] rad, got 0.0"),
    (lambda: _config(heading_limit=math.pi / 2 + 1e-9), ValueError, r"heading_limit must be in \(0, pi/2\] rad"),
    (lambda: _config(comparator_plant="model"), ValueError, r"comparator_plant must be 'hull' or 'thesis'"),
    (lambda: _config(change_to=B_AT_A), ValueError, r"change_to and change_at go together"),
    (lambda: _config(change_to="B", change_at=100.0), TypeError, r"change_to must be a Scenario, got str"),
    (lambda: _config(change_to=replace(B_AT_A, speed=5.0), change_at=100.0), ValueError,
     r"a sea change keeps the ship's speed"),
    (lambda: _config(change_to=B_AT_A, change_at=0.0), ValueError, r"change_at must be a whole multiple of Ts inside"),
    (lambda: _config(change_to=B_AT_A, change_at=300.0), ValueError, r"inside the evaluation window \(0, 300\) s"),
    (lambda: _config(change_to=B_AT_A, change_at=100.1), ValueError, r"change_at must be a whole multiple of Ts"),
    (lambda: _config(change_to=B_AT_A, change_at=100.0, wave_input="motion"), ValueError,
     r"a sea change is simulated with wave_input='force' only"),
    (lambda: _config(yaw_load="maybe"), ValueError, r"yaw_load must be True, False or 'auto', got 'maybe'"),
    (lambda: _config(reidentify=True, disturbance="slides"), ValueError, r"reidentify needs the load-disturbance"),
    (lambda: _config(command_delay=True), ValueError, r"command_delay must be 0 or 1 \(periods\), got True"),
    (lambda: _config(command_delay=2), ValueError, r"command_delay must be 0 or 1 \(periods\), got 2"),
    (lambda: _config(command_delay=1, preview="surrogate"), ValueError, r"a wave preview's leads count from the"),
    (lambda: _config(preview="sonar"), ValueError, r"preview must be one of"),
    (lambda: _config(preview="surrogate", disturbance="slides"), ValueError, r"a wave preview needs the load"),
    (lambda: _config(preview="radar", change_to=B_AT_A, change_at=100.0), ValueError,
     r"the radar preview reads one sea realisation"),
    (lambda: _config(preview="surrogate", preview_correlation=0.0), ValueError, r"preview_correlation must be in"),
    (lambda: _config(preview="surrogate", preview_correlation=1.0 + 1e-12), ValueError, r"preview_correlation must"),
    (lambda: _config(preview="radar", preview_range=(200.0, 100.0)), ValueError, r"preview_range must be \(nearest"),
    (lambda: _config(preview="radar", preview_range=(-1.0, 100.0)), ValueError, r"0 <= nearest < farthest"),
    # plant
    (lambda: SeaState(2.5, 7.5, 0.0, "bretschneider"), ValueError, r"spectrum must be one of"),
    (lambda: SeaState(2.5, 7.5, 0.0, "jonswap", tp=0.0), ValueError, r"tp must be positive, got 0.0"),
    (lambda: WaveRealisation.sample("A", 7.7), ValueError, r"sea must be a SeaState"),
    (lambda: WaveRealisation.sample(A.sea, -0.1), ValueError, r"speed must be >= 0 and finite, got -0.1"),
    (lambda: WaveRealisation.sample(A.sea, 7.7, 0, n_components=0), ValueError, r"n_components must be >= 1"),
    (lambda: jonswap_spectrum([0.5], 2.5, 8.0, gamma=0.99), ValueError, r"gamma must be >= 1, got 0.99"),
    (lambda: Rudder(stall="fall"), ValueError, r"Rudder.stall must be 'hold' or 'drop', got 'fall'"),
    (lambda: Rudder().forces(math.nan, 7.7), ValueError, r"Rudder.forces: delta and u must be finite"),
    (lambda: RudderMachinery(max_angle=0.0), ValueError, r"max_angle must be positive, got 0.0"),
    (lambda: RudderMachinery(time_constant=-0.1), ValueError, r"time_constant must be >= 0, got -0.1"),
    (lambda: RudderMachinery(delta=0.5), ValueError, r"delta must lie within \+-max_angle, got 0.5"),
    (lambda: FaultySensors({3: "stuck", 7: "melted"}), ValueError, r"unknown fault kinds \['melted'\]"),
    (lambda: fit_shaping_filter([0.5, 1.0], [0.0, 0.0]), ValueError, r"spectrum must have positive variance"),
    (lambda: cheap_control_variance_ratio(-0.5, 1.0, 0.2), ValueError, r"q, w0 and lam must be positive"),
    # estimation
    (lambda: _kf(gate=0.0), ValueError, r"gate must be a positive chi-square threshold, got 0.0"),
    (lambda: _kf(gate=True), ValueError, r"gate must be a positive chi-square threshold, got True"),
    (lambda: _kf(reinit_after=0), ValueError, r"reinit_after must be an integer >= 1 \(samples\), got 0"),
    (lambda: _kf(reinit_after=2.0), ValueError, r"reinit_after must be an integer >= 1"),
    (lambda: _kf(initial_state=np.zeros(2)), TypeError, r"initial_state must be callable"),
    (lambda: AugmentedKalmanFilter(np.eye(2), np.ones((2, 1)), np.eye(2), np.array([[1.0, 0.1], [0.0, 1.0]]),
                                   I2), ValueError, r"Q must be symmetric"),
    (lambda: ShapingFilterEstimator(random_walk=-1e-9), ValueError, r"random_walk must be a finite number >= 0"),
    # rhc
    (lambda: check_disturbance("wind"), ValueError, r"disturbance must be one of"),
    (lambda: discretize(np.eye(2), np.ones(2), 0.0), ValueError, r"Ts must be positive, got 0.0"),
    (lambda: CourseAutopilot(kp=math.nan, kd=1.0), ValueError, r"CourseAutopilot.kp must be finite"),
    (lambda: double_notch(PLANT, 0.6, 1.4, 1.0, 3.0), ValueError, r"damping must be < 1 for a notch, got 1.0"),
    (lambda: thesis_design("notch", PLANT, frequency_scale=0.0), ValueError, r"frequency_scale must be positive"),
    # rhc.studies
    (lambda: check_scheduler(8786), ValueError, r"scheduler must be 'none', 'local' or tcp://HOST:PORT, got 8786"),
    (lambda: check_grid([], [90.0], [2.5], 7.5), ValueError, r"speeds, headings and hs must each name at least one"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, controllers=("open", "lqg")), ValueError,
     r"controllers must be a list of"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, realisations=0), ValueError,
     r"realisations must be a whole number >= 1, got 0"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, realisations=True), ValueError,
     r"realisations must be a whole number >= 1, got True"),
    (lambda: run_study(("A",), ("open",), realisations=0), ValueError, r"realisations must be >= 1, got 0"),
    (lambda: run_study(("A",), ("open",), keep_results="some"), ValueError, r"keep_results must be 'none', 'first'"),
]


ACCEPTED = [
    lambda: _config(servo=0.0),                                           # >= 0
    lambda: _config(heading_limit=math.pi / 2),                           # (0, pi/2]
    lambda: _config(change_to=B_AT_A, change_at=0.25),                    # one period into the window
    lambda: _config(change_to=B_AT_A, change_at=299.75),                  # the window's last period
    lambda: _config(command_delay=1),
    lambda: _config(preview="surrogate", preview_correlation=1.0),       # (0, 1]
    lambda: _config(preview="radar", preview_range=(0.0, 100.0)),         # 0 <= nearest
    lambda: jonswap_spectrum([0.5], 2.5, 8.0, gamma=1.0),                 # >= 1: the Pierson-Moskowitz shape
    lambda: RudderMachinery(time_constant=0.0),
    lambda: RudderMachinery(delta=RudderMachinery().max_angle),          # within +-max_angle, the ends included
    lambda: _kf(reinit_after=1),
    lambda: WaveRealisation.sample(A.sea, 0.0, 0, n_components=1),        # speed >= 0, one component
    lambda: ShapingFilterEstimator(random_walk=0.0),
]


@dataclass(frozen=True)
class _Machinery(LinearHull):
    """The template's hull with the steering machinery given as a user's own class may report it."""

    name: str = "machinery"
    given: tuple = ()

    def machinery(self) -> dict:
        return {**super().machinery(), **dict(self.given)}


def _checked(**machinery):
    from plant.hulls.checks import check_vessel

    hull = _Machinery(given=tuple(machinery.items()))
    return check_vessel(hull, hull.rudder, 6.0)


REFUSED += [
    (lambda: _checked(time_constant=10.0 + 1e-9), ValueError, r"in \[0, 10\] s: steering servos answer"),
    (lambda: _checked(time_constant=-1e-9), ValueError, r"in \[0, 10\] s"),
    (lambda: _checked(max_rate=1.0 + 1e-9), ValueError, r"in \(0, 1\] rad/s: a larger value looks like degrees"),
    (lambda: _checked(max_angle=math.pi / 2 + 1e-9), ValueError, r"in \(0, 1.5708\] rad"),
]
def _rudder_checked(area):
    from plant.hulls import TemplateRudder
    from plant.hulls.checks import check_vessel

    hull = LinearHull(name="t", rudder=TemplateRudder(area))
    return check_vessel(hull, hull.rudder, 6.0)


REFUSED += [(lambda: _rudder_checked(0.25 * 90.0 * 4.2 * (1 + 1e-9)), ValueError,
             r"rudder area / \(L T\) is 0.25, expected at most 0.25: .* looks like cm\^2")]
ACCEPTED += [
    lambda: _rudder_checked(0.25 * 90.0 * 4.2),                           # a quarter of L T
    lambda: _checked(time_constant=0.0),                                  # the ideal servo
    lambda: _checked(time_constant=10.0),
    lambda: _checked(max_rate=1.0),
]


@pytest.mark.parametrize("call, error, message", REFUSED)
def test_a_bad_argument_is_refused_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", ACCEPTED)
def test_a_value_on_a_documented_boundary_is_accepted(call):
    call()
