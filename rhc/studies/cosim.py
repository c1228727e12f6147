"""The exported controller FMU in closed loop with the package's ship FMU, run by libcosim (OSP).

Three pieces (``pip install ".[fmu]"`` brings fmpy, pythonfmu and libcosimpy):

- ``build_ship_fmu`` packs ``rhc.studies.ship_fmu.RrsShip`` (the ship of one ``rrs run`` realisation) into an
  FMU with pythonfmu;
- ``system_structure`` writes the OSP system structure file that connects it with a controller FMU of
  ``rhc.export.fmu.export_fmu``: the ship's ``p, r, phi, psi, measurement_valid`` to the controller's inputs of
  the same names, the controller's ``rudder_command`` to the ship's, both stepped once per controller period;
- ``run_closed_loop`` loads that file in libcosim (libcosimpy), runs it and returns the record.

libcosim's fixed-step master steps every FMU of a step at once and passes outputs on after the step (Jacobi
order), so in a feedback loop the command computed from the measurement at ``t_k`` reaches the ship at
``t_{k+1}``: one period of latency that ``rrs run``'s loop (measure, solve, apply at once) does not have.
``rhc.studies.latency.OnePeriodLate`` gives a Python loop the same latency, for comparing like with like, and a
controller exported with ``command_delay=1`` (``RHCController``) predicts across it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

SHIP_INPUTS = ("p", "r", "phi", "psi")  # connected to the controller's inputs of the same names


@dataclass
class ClosedLoopRecord:
    """What ``run_closed_loop`` observed, one entry per controller period.

    Attributes
    ----------
    command : ndarray
        The controller's ``rudder_command`` (rad) after each step (applied by the ship over the next one).
    roll : ndarray
        The ship's true roll angle (rad) at the end of each step.
    used_fallback : ndarray of bool
        Whether the controller's step fell back (its ``used_fallback``).
    roll_rms : float
        The roll RMS (rad) over the run, over every RK4 grid point of the ship (``plant.seakeeping.rms``).
    fallback_count : int
        The controller's fallbacks over the run.
    """

    command: np.ndarray
    roll: np.ndarray
    used_fallback: np.ndarray
    roll_rms: float
    fallback_count: int


def build_ship_fmu(directory: str | Path) -> Path:
    """Pack ``rhc.studies.ship_fmu.RrsShip`` into ``<directory>/RrsShip.fmu`` with pythonfmu; returns its path."""
    from pythonfmu.builder import FmuBuilder

    from rhc.studies import ship_fmu

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    return Path(FmuBuilder.build_FMU(ship_fmu.__file__, dest=directory / "RrsShip.fmu"))


def ship_config(scenario: str, vessel: str = "", speed: float = 0.0):
    """The experiment the ship FMU sails: ``rrs run --scenario scenario [--vessel vessel] [--speed]``'s defaults.

    Parameters
    ----------
    scenario : str
        A named scenario of ``plant.scenarios``.
    vessel : str
        A hull reference as ``rrs run --vessel`` takes it; empty for the naval vessel.
    speed : float
        The ship's speed (m/s), within the hull's range; 0 for the scenario's own.

    Returns
    -------
    rhc.studies.experiment.ExperimentConfig

    Raises
    ------
    ValueError
        For an unknown scenario or hull, or a speed outside the hull's range (``ExperimentConfig``'s checks).
    """
    from dataclasses import replace

    from plant.hulls.interface import load_vessel
    from plant.scenarios import scenario as named
    from rhc.studies.experiment import ExperimentConfig

    if not (np.isfinite(speed) and speed >= 0):
        raise ValueError(f"speed must be a speed in m/s (0: the scenario's own), got {speed}")
    sc = named(scenario)
    if speed > 0:
        sc = replace(sc, speed=float(speed))
    hull, rudder = load_vessel(vessel or "naval")
    return ExperimentConfig(scenario=sc, vessel=hull, rudder=rudder)


def system_structure(controller_fmu: str, ship_fmu: str, scenario: str, seed: int, Ts: float = 0.25,
                     vessel: str = "", speed: float = 0.0) -> str:
    """The OSP system structure (OspSystemStructure.xml, version 0.1) of the closed loop.

    Parameters
    ----------
    controller_fmu, ship_fmu : str
        The FMUs' paths as the file gives them (relative to the file's folder, or absolute).
    scenario, seed, vessel, speed
        The ship FMU's parameters: the realisation of ``rrs run`` it sails (the controller's own); checked here
        by ``ship_config``, as libcosim would only abort on them.
    Ts : float
        The controller's period (s): the master's base step and both FMUs' step.
    """
    if not (np.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts must be a positive period (s), got {Ts}")
    ship_config(scenario, vessel, speed)
    links = [("ship", name, "rhc", name, "Real") for name in SHIP_INPUTS]
    links += [("ship", "measurement_valid", "rhc", "measurement_valid", "Boolean"),
              ("rhc", "rudder_command", "ship", "rudder_command", "Real")]
    connections = "\n".join(
        "    <VariableConnection>\n"
        f"      <Variable simulator=\"{a}\" name=\"{x}\"/>\n"
        f"      <Variable simulator=\"{b}\" name=\"{y}\"/>\n"
        "    </VariableConnection>" for a, x, b, y, _ in links)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">\n'
        "  <StartTime>0.0</StartTime>\n"
        f"  <BaseStepSize>{Ts!r}</BaseStepSize>\n"
        "  <Algorithm>fixedStep</Algorithm>\n"
        "  <Simulators>\n"
        f"    <Simulator name=\"rhc\" source={quoteattr(str(controller_fmu))} stepSize=\"{Ts!r}\"/>\n"
        f"    <Simulator name=\"ship\" source={quoteattr(str(ship_fmu))} stepSize=\"{Ts!r}\">\n"
        "      <InitialValues>\n"
        f"        <InitialValue variable=\"scenario\"><String value={quoteattr(scenario)}/></InitialValue>\n"
        f"        <InitialValue variable=\"seed\"><Integer value=\"{int(seed)}\"/></InitialValue>\n"
        f"        <InitialValue variable=\"vessel\"><String value={quoteattr(vessel)}/></InitialValue>\n"
        f"        <InitialValue variable=\"speed\"><Real value=\"{float(speed)!r}\"/></InitialValue>\n"
        "      </InitialValues>\n"
        "    </Simulator>\n"
        "  </Simulators>\n"
        "  <Connections>\n"
        f"{connections}\n"
        "  </Connections>\n"
        "</OspSystemStructure>\n")


def run_closed_loop(structure: str | Path, duration: float) -> ClosedLoopRecord:
    """Run the system structure file ``structure`` in libcosim for ``duration`` s (a whole number of periods).

    Raises
    ------
    RuntimeError
        When libcosim cannot load the file or a step fails (libcosim's own log says why).
    """
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    ex = CosimExecution.from_osp_config_file(str(structure))
    if ex is None:
        raise RuntimeError(f"libcosim could not load {structure}")
    index = {info.name.decode(): info.index for info in ex.slave_infos()}
    refs = {s: {v.name.decode(): v.reference for v in ex.slave_variables(index[s])} for s in ("rhc", "ship")}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    Ts = _base_step(structure)
    n = int(round(duration / Ts))
    if n < 1 or abs(n * Ts - duration) > 1e-9:
        raise ValueError(f"duration ({duration} s) must be a whole number of periods ({Ts} s)")
    command, roll, fell_back = np.empty(n), np.empty(n), np.zeros(n, dtype=bool)
    for k in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim's step {k} failed (see libcosim's log)")
        command[k] = obs.last_real_values(index["rhc"], [refs["rhc"]["rudder_command"]])[0]
        roll[k] = obs.last_real_values(index["ship"], [refs["ship"]["roll"]])[0]
        fell_back[k] = obs.last_boolean_values(index["rhc"], [refs["rhc"]["used_fallback"]])[0]
    rms = obs.last_real_values(index["ship"], [refs["ship"]["roll_rms"]])[0]
    fallbacks = obs.last_integer_values(index["rhc"], [refs["rhc"]["fallback_count"]])[0]
    return ClosedLoopRecord(command, roll, fell_back, float(rms), int(fallbacks))


def _base_step(structure: str | Path) -> float:
    import xml.etree.ElementTree as ET

    root = ET.parse(structure).getroot()
    node = next(el for el in root.iter() if el.tag.endswith("BaseStepSize"))
    return float(node.text)
