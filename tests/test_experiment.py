"""The experiment's configuration (rhc.studies.experiment.ExperimentConfig): each refusal at its boundary, with
the message naming the argument and the reason, and each value on a documented boundary accepted."""

import math
from dataclasses import replace

import pytest

from plant.hulls.checks import check_vessel
from plant.hulls.container import ContainerRudder
from plant.scenarios import scenario
from rhc.studies.experiment import ExperimentConfig

B_AT_A = scenario("B")


def _config(**given):
    return replace(ExperimentConfig(), **given)


@pytest.mark.parametrize("call, error, message", [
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
])
def test_a_bad_argument_is_refused_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", [
    lambda: _config(servo=0.0),                                           # >= 0
    lambda: _config(heading_limit=math.pi / 2),                           # (0, pi/2]
    lambda: _config(change_to=B_AT_A, change_at=0.25),                    # one period into the window
    lambda: _config(change_to=B_AT_A, change_at=299.75),                  # the window's last period
    lambda: _config(command_delay=1),
    lambda: _config(preview="surrogate", preview_correlation=1.0),        # (0, 1]
    lambda: _config(preview="radar", preview_range=(0.0, 100.0)),         # 0 <= nearest
])
def test_a_value_on_a_documented_boundary_is_accepted(call):
    call()


def test_the_documented_edges_of_the_servo_model_the_window_and_the_weights_scaling():
    """The servo is in the RHC's model from half a control period on (``SERVO_MODEL_MIN`` = 0.5: 0.125 s at
    0.25 s is in, 0.12 s is not); a window of ``WINDOW_MAX`` = 1800 s is accepted and one sample more is not;
    the container ship's weights are the naval vessel's with ``Qp / s^2``, ``Sp / s^4``, ``R a^2``, where
    ``s`` is the ratio of the roll frequencies, here from the roll periods ``check_vessel`` measures."""
    from plant.hulls.container import ContainerShip
    from plant.hulls.linearize import rudder_authority
    from plant.hulls.naval import NavalVessel
    from rhc.cost import RHCWeights
    from rhc.studies.experiment import SERVO_MODEL_MIN, WINDOW_MAX, hull_weights

    assert SERVO_MODEL_MIN == 0.5 and WINDOW_MAX == 1800.0
    assert ExperimentConfig(servo=0.125).model_servo_time_constant == 0.125
    assert ExperimentConfig(servo=0.12).model_servo_time_constant == 0.0
    assert ExperimentConfig(duration=1800.0).duration == 1800.0
    with pytest.raises(ValueError, match="duration must be between"):
        ExperimentConfig(duration=1800.25)
    ship, naval = ContainerShip(), NavalVessel()
    rudder, U = ship.default_rudder(), 7.0
    s = check_vessel(naval, naval.default_rudder(), U)["roll_period"] / check_vessel(ship, rudder, U)["roll_period"]
    a = rudder_authority(ship, rudder, U) / rudder_authority(naval, naval.default_rudder(), U)
    base, w = RHCWeights(), hull_weights(ship, rudder, U)
    assert s < 0.5  # a slow hull: every scaled weight moves
    assert w.Qp == pytest.approx(base.Qp / s**2, rel=1e-9) and w.Sp == pytest.approx(base.Sp / s**4, rel=1e-9)
    assert w.R == pytest.approx(base.R * a**2, rel=1e-12) and (w.Qphi, w.Qpsi) == (base.Qphi, base.Qpsi)


def test_a_runs_bound_violations_count_commands_beyond_the_angle_and_steps_beyond_rate_times_ts():
    """``measure``'s ``bound_violations``: commands beyond ``u_max`` plus steps between commands (from the one
    handed over) beyond ``rate * Ts`` per sample, counted by hand on a command record put into an open-loop
    run: 25 deg and 20 deg/s at 0.25 s allow 5 deg a sample."""
    import numpy as np

    from plant.units import DEG
    from rhc.studies.experiment import Realisation, measure

    config = ExperimentConfig(scenario=scenario("A"), duration=10.0, identification_time=60.0)
    real = Realisation(config, 0)
    real.evaluate("open")
    res = real.results["open"]
    assert (config.u_max, config.rate, config.Ts) == pytest.approx((25 * DEG, 20 * DEG, 0.25), rel=1e-12)
    commands = np.zeros(res.command.size)
    # Steps 4.9, 4.9, 4.99, 5.21, 6, -6, -4.5, -4.5, -4.5, -4.5, -2: three beyond 5 deg; 26 deg beyond 25.
    commands[:10] = np.array([4.9, 9.8, 14.79, 20.0, 26.0, 20.0, 15.5, 11.0, 6.5, 2.0]) * DEG
    res.command = commands
    assert measure(res, res, "open", config, 0.0).bound_violations == 4
    assert measure(res, res, "open", config, -1.0 * DEG).bound_violations == 5  # and the first step, 5.9 deg


def test_a_runs_roll_measures_are_the_thesis_formulas_of_its_roll_record():
    """``measure`` on a record whose roll is half the open loop's: the roll RMS is the SD of the roll, its
    variance reduction 75 % (thesis eq. 4.7), and ``rro_5deg_pct`` the reduction of the probability of roll
    peaks above 5 deg, ``100 (1 - exp(-phi*^2 / (2 s_on^2)) / exp(-phi*^2 / (2 s_off^2)))`` (Rayleigh peaks,
    thesis eq. 4.8-4.9) with the two variances; the heading and rudder figures are those of their records."""
    import copy

    import numpy as np

    from plant.units import DEG
    from rhc.studies.experiment import Realisation, measure

    config = ExperimentConfig(scenario=scenario("A"), duration=20.0, identification_time=60.0)
    real = Realisation(config, 0)
    real.evaluate("open")
    open_res = real.results["open"]
    res = copy.deepcopy(open_res)
    res.state[:, 4] *= 0.5
    m = measure(res, open_res, "half", config, 0.0)
    v_on, v_off = np.var(0.5 * open_res.state[:, 4]), np.var(open_res.state[:, 4])
    assert m.roll_rms == pytest.approx(math.sqrt(v_on), rel=1e-12)
    assert m.roll_rms_open == pytest.approx(math.sqrt(v_off), rel=1e-12)
    assert m.roll_var_reduction_pct == pytest.approx(75.0, rel=1e-12)
    peaks_on, peaks_off = math.exp(-(5 * DEG) ** 2 / (2 * v_on)), math.exp(-(5 * DEG) ** 2 / (2 * v_off))
    assert 5.0 < 100 * (1 - peaks_on / peaks_off) < 95.0  # a record where the figure tells something
    assert m.rro_5deg_pct == pytest.approx(100 * (1 - peaks_on / peaks_off), rel=1e-9)
    assert m.yaw_rms == pytest.approx(float(np.std(res.state[:, 5])), rel=1e-12)
    assert m.max_abs_heading_deviation == float(np.abs(res.state[:, 5]).max())
    assert m.rudder_rms == pytest.approx(float(np.std(res.delta)), rel=1e-12)
    assert (m.max_abs_rudder, m.max_abs_rudder_rate) == (np.abs(res.delta).max(), np.abs(res.delta_rate).max())
