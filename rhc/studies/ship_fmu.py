"""The package's simulated ship as an FMI 2.0 co-simulation slave (pythonfmu), for a closed loop in libcosim.

The slave sails one realisation of ``rrs run``'s experiment (``rhc.studies.experiment.Realisation``: the same
waves, hull, rudder machinery and sensor noise for the same scenario and seed) over its evaluation window: FMU
time 0 is the end of the open-loop identification, where ``rrs run`` hands the ship over to a controller. Each
``do_step`` of one controller period ``Ts`` holds the input ``rudder_command`` (rad) and integrates the hull
(``plant.simulation.ShipSimulator``, RK4 at the realisation's ``dt``) from the state the last step left; the
outputs are then the measurement at the step's end (``p``, ``r``, ``phi``, ``psi``: the realisation's noisy
sensors, drawn in the order ``rrs run`` draws them), ``measurement_valid``, the true roll angle ``roll`` and
the roll RMS so far ``roll_rms`` (the record statistic of thesis eq. 4.7 [Macovez2008], over every RK4 grid point as
``plant.seakeeping.rms`` takes it). Before the first step the outputs are the measurement at time 0.

Its parameters are ``scenario`` (a named scenario of ``plant.scenarios``, e.g. "A", "B" or "C" of the slides
[DeDona2004]), ``seed``, ``vessel`` (empty: the naval vessel; else a hull reference as ``rrs run --vessel`` takes it)
and ``speed`` (m/s; 0: the scenario's own), the experiment of ``rhc.studies.cosim.ship_config``. The slave needs the
Python environment that built it (``rudder-rhc`` and pythonfmu installed): it is a test ship, not a model to hand
over.
"""

from __future__ import annotations

import math

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String


class RrsShip(Fmi2Slave):
    """The ship of one ``rrs run`` realisation, one controller period per step (module docstring)."""

    author = "rudder-rhc"
    description = "The simulated ship of one rrs run realisation (rhc.studies.ship_fmu)"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.scenario, self.seed, self.vessel, self.speed = "A", 0, "", 0.0
        self.rudder_command = 0.0
        self.p = self.r = self.phi = self.psi = 0.0
        self.measurement_valid = True
        self.roll = self.roll_rms = 0.0
        self.Ts = 0.25
        for name in ("scenario", "vessel"):
            self.register_variable(String(name, causality=Fmi2Causality.parameter,
                                          variability=Fmi2Variability.fixed))
        self.register_variable(Integer("seed", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Real("speed", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("rudder_command", causality=Fmi2Causality.input))
        # SI units throughout (rad, rad/s, s); pythonfmu declares no units.
        for name in ("p", "r", "phi", "psi", "roll", "roll_rms"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        self.register_variable(Boolean("measurement_valid", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(Real("Ts", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self._ship = None

    def exit_initialization_mode(self) -> None:
        from plant.sensors.motion import Sensors
        from rhc.studies.cosim import ship_config
        from rhc.studies.experiment import Realisation

        config = ship_config(self.scenario, self.vessel, float(self.speed))
        real = Realisation(config, int(self.seed))
        noise = np.random.default_rng()
        noise.bit_generator.state = real._eval_state
        self._ship = real.sim
        self._sensors = Sensors(config.sensor_noise, noise)
        self._quiet = Sensors(noise_std=(0.0, 0.0, 0.0, 0.0), seed=0)
        self._t, self._x, self._delta = config.identification, real.x_id, real.d_id
        self.Ts = config.Ts
        # Running sums of the roll over the RK4 grid so far (the step's end point is counted by the next step).
        self._n, self._sum, self._sum2 = 0, 0.0, 0.0
        self._measure(self._x)

    def _measure(self, x) -> None:
        """Outputs at the state ``x``: the sensors' draw of this sample and the true roll."""
        y = self._sensors.measure(*x[2:6])
        self.measurement_valid = y is not None
        self.p, self.r, self.phi, self.psi = (math.nan,) * 4 if y is None else (float(v) for v in y)
        self.roll = float(x[4])

    def do_step(self, current_time: float, step_size: float) -> bool:
        if abs(step_size - self.Ts) > 1e-9:
            self.log(f"the ship steps once per controller period Ts = {self.Ts} s, got {step_size} s")
            return False

        from rhc.studies.limits import Plan

        res, self._x, self._delta = self._ship.run(Plan([float(self.rudder_command)]), self.Ts, self._t, self._x,
                                                   self._delta, self._quiet, self.Ts)
        self._t += self.Ts
        grid = res.roll[:-1]
        self._n += grid.size
        self._sum += float(np.sum(grid))
        self._sum2 += float(np.sum(grid * grid))
        n, mean = self._n + 1, (self._sum + self._x[4]) / (self._n + 1)
        self.roll_rms = math.sqrt(max((self._sum2 + self._x[4] ** 2) / n - mean * mean, 0.0))
        self._measure(self._x)
        return True

