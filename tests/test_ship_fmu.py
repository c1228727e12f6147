"""The ship as an FMI slave (rhc.studies.ship_fmu), stepped here in Python as a master would step it: one
controller period per step, and its outputs those of one run of the same realisation over the same commands."""

import numpy as np
import pytest

from plant import seakeeping as sk
from plant.sensors.motion import Sensors
from rhc.studies.cosim import ship_config
from rhc.studies.experiment import Realisation
from rhc.studies.limits import Plan
from rhc.studies.ship_fmu import RrsShip


@pytest.fixture()
def ship():
    slave = RrsShip(instance_name="ship")
    slave.exit_initialization_mode()  # the default parameters: scenario A, seed 0, the naval vessel
    return slave


def test_the_ship_steps_one_controller_period_and_refuses_any_other(ship):
    """A step of 0.5 s (or 0.25 s plus 1e-6) is refused and leaves the ship where it was; 0.25 s is taken."""
    t, x = ship._t, ship._x.copy()
    for step in (0.5, 0.25 + 1e-6, 0.125):
        assert ship.do_step(0.0, step) is False
        assert ship._t == t and np.array_equal(ship._x, x)
    assert ship.do_step(0.0, 0.25) is True and ship._t == t + 0.25


def test_the_ships_roll_and_running_roll_rms_are_one_runs_over_the_same_commands(ship):
    """Eight steps under commands that vary step to step: the roll at each step's end and the roll RMS so far
    equal those of one noiseless run of the realisation over the whole plan, the RMS over its every RK4 grid
    point (``plant.seakeeping.rms``) to 1e-12."""
    commands = 0.2 * np.sin(np.arange(8))
    rms, roll = [], []
    for c in commands:
        ship.rudder_command = float(c)
        assert ship.do_step(0.0, 0.25)
        rms.append(ship.roll_rms), roll.append(ship.roll)
    config = ship_config("A", "", 0.0)
    real = Realisation(config, 0)
    quiet = Sensors(noise_std=(0.0, 0.0, 0.0, 0.0), seed=0)
    for k in (1, 5, 8):
        res, x_end, _ = real.sim.run(Plan(commands[:k]), 0.25 * k, config.identification, real.x_id, real.d_id,
                                     quiet, 0.25)
        assert rms[k - 1] == pytest.approx(sk.rms(res.roll), rel=1e-12, abs=1e-15)
        assert roll[k - 1] == pytest.approx(x_end[4], rel=1e-12, abs=1e-15)


def test_the_ships_measurements_are_those_rrs_run_draws_for_the_same_realisation(ship):
    """The ship's noisy outputs p, r, phi, psi at the start and after each of seven steps are the measurements
    of ``rrs run``'s evaluation of the same realisation (``Realisation.run_controller``: the same sensor-noise
    draws) over the same commands, to rounding."""
    commands = 0.2 * np.sin(np.arange(8))
    got = [(ship.p, ship.r, ship.phi, ship.psi)]
    for c in commands[:7]:
        ship.rudder_command = float(c)
        assert ship.do_step(0.0, 0.25)
        got.append((ship.p, ship.r, ship.phi, ship.psi))
    res = Realisation(ship_config("A", "", 0.0), 0).run_controller(Plan(commands), "plan")
    np.testing.assert_allclose(got, res.y[:8], rtol=0, atol=1e-14)
    assert np.abs(np.diff(res.y[:8, 2])).max() > 1e-3  # the roll moves: the comparison is not of constants
