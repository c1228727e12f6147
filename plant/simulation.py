"""Closed-loop time-domain simulation of the ship in a seaway (thesis fig. 2.1; slides pages 41-50).

The plant is any hull of the ``plant.hulls.interface.Vessel`` interface (its nonlinear right-hand side with its rudder
and propulsion, ``Vessel.simulation_rhs``), the steering machinery (``plant.rudder.RudderMachinery``, with the
hull's own limits and servo unless overridden), and the wave loads of one realisation:

- ``wave_input="force"`` (default): force superposition, the sway force and roll and yaw moments of
  ``plant.sea.wave_loads`` act on the nonlinear hull;
- ``wave_input="motion"``: motion superposition as on the slides, the hull sees only the rudder and the
  wave-induced roll angle and rate of ``plant.sea.wave_response.roll_disturbance`` are added at the output.

The hull is integrated with the classical fixed-step Runge-Kutta scheme (RK4, default step 0.125 s, two per
control period; the convergence test halves it). Against a 0.025 s step the roll differs by at most 3e-5 of
its peak in scenarios A, B and C, and the RK4 work is 2.5 times less than at 0.05 s. The rudder angle inside
a step is the machinery's *exact* trajectory at the RK4 stages (``RudderMachinery.advance``), and the wave
loads are evaluated beforehand on the half-step grid by ``harmonic_sum``. A controller is sampled every
``Ts`` (0.25 s): it receives ``y = [p, r, phi, psi]`` from the sensors and its command is held (zero-order
hold) until the next sample.

The right-hand side is evaluated in plain Python floats on this hot path (one RK4 stage of the naval vessel is
a few microseconds); ``tests/test_simulation.py`` checks it against ``NavalVessel.derivatives``.

Sources: the thesis [Macovez2008], the slides [DeDona2004].
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from plant.hulls.interface import Vessel, check_protocol, check_speed, own_rudder
from plant.rudder import RudderMachinery
from plant.sea.wave_loads import WaveLoads
from plant.sensors.motion import Sensors


def _naval() -> Vessel:
    from plant.hulls.naval import NavalVessel

    return NavalVessel()


class Controller(Protocol):
    """The controller interface ``rhc.interface.Controller``: ``step(y, u_prev=None) -> float`` (rudder
    command in rad), ``reset(x0=None)`` and a ``telemetry`` object with ``status``, ``used_fallback``,
    ``fallback_count`` and ``fault_counts`` (restated here so that the plant does not import the controller
    library)."""

    def step(self, y, u_prev: float | None = None) -> float: ...

    def reset(self, x0=None) -> None: ...

    @property
    def telemetry(self): ...


@dataclass
class SimulationResult:
    """Time series of one run.

    Attributes
    ----------
    t : (n,) s, at the integration step
    state : (n, 6) ``[u, v, p, r, phi, psi]`` (with the wave-induced roll added under motion superposition)
    accel : (n, 3) ``[v', p', r']`` from the model derivative (not differenced)
    delta, delta_rate : (n,) actual rudder angle (rad) and rate (rad/s)
    t_ctrl : (m,) controller sample times; ``y`` (m, 4) measurements; ``command`` (m,) commands (rad)
    status : list of str, per controller sample: ``"fallback"``, else the telemetry status (``"solved"``, ``"n/a"``)
    fallbacks : int, controller fallbacks during the run
    faults : dict, the controller's ``fault_counts`` during the run (empty if it counts none)
    meta : dict, what was simulated (scenario, controller, seeds)
    """

    t: np.ndarray
    state: np.ndarray
    accel: np.ndarray
    delta: np.ndarray
    delta_rate: np.ndarray
    t_ctrl: np.ndarray
    y: np.ndarray
    command: np.ndarray
    status: list
    fallbacks: int = 0
    meta: dict = field(default_factory=dict)
    faults: dict = field(default_factory=dict)

    @property
    def roll(self) -> np.ndarray:
        return self.state[:, 4]

    @property
    def roll_rate(self) -> np.ndarray:
        return self.state[:, 2]

    @property
    def roll_acceleration(self) -> np.ndarray:
        return self.accel[:, 1]

    @property
    def yaw(self) -> np.ndarray:
        return self.state[:, 5]

    @property
    def speed(self) -> np.ndarray:
        return self.state[:, 0]

    def columns(self) -> dict[str, np.ndarray]:
        """The integration-step time series by name (SI units, radians)."""
        return {"t": self.t, "u": self.state[:, 0], "v": self.state[:, 1], "p": self.state[:, 2],
                "r": self.state[:, 3], "phi": self.state[:, 4], "psi": self.state[:, 5], "v_dot": self.accel[:, 0],
                "p_dot": self.accel[:, 1], "r_dot": self.accel[:, 2], "delta": self.delta,
                "delta_rate": self.delta_rate}

    def to_csv(self, path=None) -> str:
        """Write the integration-step series as CSV (to ``path`` if given); returns the text."""
        cols = self.columns()
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(list(cols))
        for row in zip(*cols.values(), strict=True):
            w.writerow([f"{x:.9g}" for x in row])
        text = buf.getvalue()
        if path is not None:
            with open(path, "w", newline="") as fh:
                fh.write(text)
        return text

    def to_json(self, path=None) -> str:
        """Write the whole result (series, controller samples, meta) as JSON; returns the text."""
        data = {k: v.tolist() for k, v in self.columns().items()}
        data.update({"t_ctrl": self.t_ctrl.tolist(), "y": self.y.tolist(), "command": self.command.tolist(),
                     "status": list(self.status), "fallbacks": self.fallbacks, "faults": self.faults,
                     "meta": self.meta})
        text = json.dumps(data)
        if path is not None:
            with open(path, "w") as fh:
                fh.write(text)
        return text


@dataclass
class ShipSimulator:
    """The simulated ship: hull, rudder, machinery, propulsion and the waves of one realisation.

    Parameters
    ----------
    vessel : Vessel
        Any hull of the ``plant.hulls.interface.Vessel`` interface; default the naval vessel.
    rudder
        Its rudder; default ``vessel.default_rudder()``.
    speed : float
        Service speed (m/s); sets the propulsion and the initial surge speed.
    loads : WaveLoads or None
        Wave loads of a realisation; ``None`` for calm water.
    wave_input : {"force", "motion"}
    dt : float
        RK4 step (s), a divisor of ``Ts``.
    machinery : dict
        Keyword arguments of ``RudderMachinery`` (``max_angle``, ``max_rate``, ``time_constant``) that override
        the hull's own (``vessel.machinery()``).
    """

    vessel: Vessel = field(default_factory=_naval)
    rudder: object = None
    speed: float = 7.717
    loads: WaveLoads | None = None
    wave_input: str = "force"
    dt: float = 0.125
    machinery: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.wave_input not in ("force", "motion"):
            raise ValueError(f"wave_input must be 'force' or 'motion', got {self.wave_input!r}")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be positive, got {self.dt}")
        check_protocol(self.vessel)
        check_speed(self.vessel, self.speed)
        self.rudder = own_rudder(self.vessel, self.rudder)
        self._x0, self._f = self.vessel.simulation_rhs(self.rudder, self.speed)
        RudderMachinery(**self.machinery_settings)  # validate early
        # The wave series of the last window: every controller of a realisation sails the same one, and the
        # harmonic sum of 1000 components is a tenth of a run's time.
        self._waves_cache: tuple | None = None

    @property
    def machinery_settings(self) -> dict:
        """The steering machinery in force: the hull's own, overridden by ``machinery``."""
        return {**self.vessel.machinery(), **self.machinery}

    def initial_state(self) -> np.ndarray:
        """The simulated state ``[u, v, p, r, phi, psi, *extra]`` in straight-ahead trim at ``speed``."""
        return self._x0.copy()

    def _wave_series(self, t_half: np.ndarray):
        if self.loads is None:
            z = np.zeros_like(t_half)
            return z, z, z, None
        if self.wave_input == "force":
            Y, K, N = self.loads.forces(t_half)
            return Y, K, N, None
        from plant.sea.wave_response import motion_gain

        r = self.loads.realisation
        g = motion_gain(self.vessel, self.rudder, r.speed, r.sea.heading, r.omega)
        jw = 1j * r.omega_e
        # phi_w, p_w and p_w' of the linear roll response (slides eq. (7)).
        out = r.response(t_half, np.vstack([g[3], g[1], jw * g[1], jw * g[0], jw * g[2]]))
        z = np.zeros_like(t_half)
        return z, z, z, out

    def run(self, controller: Controller | None, duration: float, t0: float = 0.0, x0=None,
            delta0: float = 0.0, sensors: Sensors | None = None,
            Ts: float = 0.25, observer=None) -> tuple[SimulationResult, np.ndarray, float]:
        """Simulate ``duration`` seconds from time ``t0`` and state ``x0``.

        Parameters
        ----------
        controller : Controller or None
            Sampled every ``Ts``; ``None`` keeps the rudder at ``delta0``.
        duration : float
            Length of the run (s), a multiple of ``Ts``.
        t0 : float
            Start time in the wave realisation (s).
        x0 : array, optional
            Initial simulated state ``[u, v, p, r, phi, psi, *extra]`` of the hull (without motion-superposed
            waves); default ``initial_state()``.
        delta0 : float
            Initial rudder angle (rad); clipped to the machinery's magnitude limit.
        sensors : Sensors, optional
            Default: noiseless.
        observer : callable, optional
            ``observer(t, x, delta)`` is called before each controller sample with the true hull state
            ``x = [u, v, p, r, phi, psi]`` and rudder angle: for experiments that give a controller the
            true state (loss decomposition), never for a controller that could run on a ship.

        Returns
        -------
        (SimulationResult, final hull state (6,), final rudder angle)
        """
        sub, n_ctrl = self._grid(duration, Ts)
        sensors = sensors or Sensors(noise_std=(0.0, 0.0, 0.0, 0.0), seed=0)
        mach = RudderMachinery(**self.machinery_settings)
        mach.reset(min(max(float(delta0), -mach.max_angle), mach.max_angle))
        x = self.initial_state() if x0 is None else np.asarray(x0, dtype=float).copy()
        if x.shape != self._x0.shape or not np.all(np.isfinite(x)):
            raise ValueError(f"x0 must be {self._x0.size} finite numbers [u, v, p, r, phi, psi, ...] of this hull")
        n = n_ctrl * sub
        key = (float(t0), n)
        if self._waves_cache is None or self._waves_cache[0] != key:
            Yw, Kw, Nw, motion = self._wave_series(t0 + 0.5 * self.dt * np.arange(2 * n + 1))
            self._waves_cache = (key, (Yw.tolist(), Kw.tolist(), Nw.tolist()), motion)
        _, waves, motion = self._waves_cache
        mp = None if motion is None else motion.T
        states, accel, deltas = np.empty((n + 1, x.size)), np.empty((n + 1, 3)), np.empty(n + 1)
        t_ctrl = t0 + Ts * np.arange(n_ctrl)
        Y_meas, commands, status = np.empty((n_ctrl, 4)), np.empty(n_ctrl), []
        command = float(delta0)
        tel0 = controller.telemetry if controller is not None else None
        state = tuple(x.tolist())
        for j in range(n_ctrl):
            k = j * sub
            p, r, phi, psi = state[2:6]
            if mp is None:
                y = sensors.measure(p, r, phi, psi)
            else:
                y = sensors.measure(p + mp[2 * k, 1], r, phi + mp[2 * k, 0], psi)
            Y_meas[j] = np.nan if y is None else y
            if observer is not None:
                observer(t_ctrl[j], state, mach.delta)
            if controller is not None:
                command = float(controller.step(y))
                tel = controller.telemetry
                status.append("fallback" if tel.used_fallback else tel.status)
            else:
                status.append("n/a")
            commands[j] = command
            state = self._integrate(state, command, mach, k, sub, waves, states, accel, deltas)
        self._record(state, mach.delta, n, waves, states, accel, deltas)
        final = states[n].copy()
        if mp is not None:
            _superpose_motion(states, accel, mp[::2])
        rate = np.empty_like(deltas)
        rate[:-1] = np.diff(deltas) / self.dt
        rate[-1] = rate[-2] if n > 0 else 0.0
        fallbacks, faults = 0, {}
        if controller is not None:
            tel = controller.telemetry
            fallbacks = tel.fallback_count - tel0.fallback_count
            faults = {key: val - tel0.fault_counts.get(key, 0) for key, val in tel.fault_counts.items()}
        res = SimulationResult(t0 + self.dt * np.arange(n + 1), states, accel, deltas, rate, t_ctrl, Y_meas,
                               commands, status, fallbacks, faults=faults)
        return res, final, mach.delta

    def _grid(self, duration: float, Ts: float) -> tuple[int, int]:
        """``(RK4 steps per sample, samples)`` of a run, checking that the periods divide each other."""
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration must be positive, got {duration}")
        if not (math.isfinite(Ts) and Ts > 0):
            raise ValueError(f"Ts must be positive, got {Ts}")
        sub = int(round(Ts / self.dt))
        if sub < 1 or abs(sub * self.dt - Ts) > 1e-9:
            raise ValueError(f"Ts ({Ts}) must be a whole multiple of dt ({self.dt})")
        n_ctrl = int(round(duration / Ts))
        if abs(n_ctrl * Ts - duration) > 1e-9:
            raise ValueError(f"duration ({duration}) must be a whole multiple of Ts ({Ts})")
        return sub, n_ctrl

    def _integrate(self, state, command, mach, k, sub, waves, states, accel, deltas):
        """``sub`` RK4 steps from grid point ``k`` with the command held; records each start point."""
        f, h = self._f, self.dt
        hh, s6 = 0.5 * h, h / 6.0
        Yw, Kw, Nw = waves
        for _ in range(sub):
            i2 = 2 * k
            d0 = mach.delta
            d1 = mach.advance(command, hh)
            d2 = mach.advance(command, hh)
            k1 = f(state, d0, Yw[i2], Kw[i2], Nw[i2])
            states[k] = state
            accel[k] = k1[1:4]
            deltas[k] = d0
            # Lists and zip without a keyword: the hull's f returns one derivative per state (its contract), and
            # zip's keyword path costs 40 % more per stage on this loop.
            k2 = f([a + hh * b for a, b in zip(state, k1)], d1, Yw[i2 + 1], Kw[i2 + 1], Nw[i2 + 1])  # noqa: B905
            k3 = f([a + hh * b for a, b in zip(state, k2)], d1, Yw[i2 + 1], Kw[i2 + 1], Nw[i2 + 1])  # noqa: B905
            k4 = f([a + h * b for a, b in zip(state, k3)], d2, Yw[i2 + 2], Kw[i2 + 2], Nw[i2 + 2])  # noqa: B905
            state = [a + s6 * (b1 + 2 * b2 + 2 * b3 + b4)
                     for a, b1, b2, b3, b4 in zip(state, k1, k2, k3, k4)]  # noqa: B905
            k += 1
        return state

    def _record(self, state, delta, k, waves, states, accel, deltas) -> None:
        """The last grid point (state, derivative and rudder angle) after the final step."""
        Yw, Kw, Nw = waves
        kf = self._f(state, delta, Yw[2 * k], Kw[2 * k], Nw[2 * k])
        states[k] = state
        accel[k] = kf[1:4]
        deltas[k] = delta


def _superpose_motion(states: np.ndarray, accel: np.ndarray, w: np.ndarray) -> None:
    """Motion superposition (slides): add the linear wave response ``[phi_w, p_w, p_w', v_w, r_w]`` at the output."""
    states[:, 4] += w[:, 0]
    states[:, 2] += w[:, 1]
    accel[:, 1] += w[:, 2]
    states[:, 1] += w[:, 3]
    states[:, 3] += w[:, 4]
