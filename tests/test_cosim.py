"""The libcosim closed loop (rhc.studies.cosim): its system structure read back by an XML parser, the ship FMU's
parameters checked before libcosim sees them, and the loop itself against the Python loop with the same latency
(its controller FMU built as tests/test_export.py builds it)."""

import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_export import TOLERANCE, _libcosim, _unavailable

from plant.hulls.container import ContainerShip
from plant.scenarios import scenario
from rhc.export import find_compiler
from rhc.studies.cosim import SHIP_INPUTS, _base_step, ship_config, system_structure
from rhc.studies.experiment import ExperimentConfig

NS = "{http://opensimulationplatform.com/MSMI/OSPSystemStructure}"


@pytest.mark.parametrize("given, says", [
    ({"scenario": "Z"}, "scenario must be one of"),
    ({"speed": 20.0}, "speed 20.0 m/s lies outside the naval model's validity range"),
    ({"speed": -1.0}, "speed must be a speed in m/s"),
    ({"speed": float("nan")}, "speed must be a speed in m/s"),
    ({"vessel": "no_such_module:Hull"}, "cannot import no_such_module"),
    ({"Ts": 0.0}, "Ts must be a positive period"),
])
def test_the_ship_fmus_parameters_are_checked_before_libcosim_sees_them(given, says):
    """libcosim aborts the process on a slave that fails to initialise: ``system_structure`` refuses first,
    with ``ship_config``'s (``ExperimentConfig``'s) messages."""
    with pytest.raises(ValueError, match=says):
        system_structure("rhc.fmu", "RrsShip.fmu", **{"scenario": "A", "seed": 0, **given})


def test_the_structure_connects_the_ship_and_the_controller_both_ways_at_the_controllers_period(tmp_path):
    """Parsed by ElementTree: both FMUs at the given paths (quoted as XML needs), stepped at Ts, which is also
    the master's base step (and ``_base_step`` reads it back); the ship's initial values are the arguments;
    the ship's p, r, phi, psi and measurement_valid go to the controller's inputs of the same names and the
    controller's rudder_command to the ship's, nothing else."""
    text = system_structure("a&b/rhc.fmu", "RrsShip.fmu", "B", 7, Ts=0.2, vessel="container", speed=8.0)
    root = ET.fromstring(text)
    assert root.tag == f"{NS}OspSystemStructure" and root.get("version") == "0.1"
    assert float(root.find(f"{NS}BaseStepSize").text) == 0.2
    assert root.find(f"{NS}Algorithm").text == "fixedStep"
    sims = {s.get("name"): s for s in root.iter(f"{NS}Simulator")}
    assert sims["rhc"].get("source") == "a&b/rhc.fmu" and sims["ship"].get("source") == "RrsShip.fmu"
    assert {float(s.get("stepSize")) for s in sims.values()} == {0.2}
    values = {v.get("variable"): v[0] for v in sims["ship"].iter(f"{NS}InitialValue")}
    assert {k: (v.tag[len(NS):], v.get("value")) for k, v in values.items()} == {
        "scenario": ("String", "B"), "seed": ("Integer", "7"), "vessel": ("String", "container"),
        "speed": ("Real", "8.0")}
    links = {tuple((v.get("simulator"), v.get("name")) for v in c) for c in root.iter(f"{NS}VariableConnection")}
    want = {(("ship", n), ("rhc", n)) for n in (*SHIP_INPUTS, "measurement_valid")}
    assert links == want | {(("rhc", "rudder_command"), ("ship", "rudder_command"))}
    assert SHIP_INPUTS == ("p", "r", "phi", "psi")
    path = tmp_path / "OspSystemStructure.xml"
    path.write_text(text)
    assert _base_step(path) == 0.2


def test_the_ship_fmu_sails_rrs_runs_experiment_of_its_parameters():
    """``ship_config`` is ``rrs run``'s default experiment of the scenario, hull and speed: speed 0 keeps the
    scenario's own, another replaces it; an empty hull is the naval vessel."""
    assert ship_config("A") == ExperimentConfig(scenario=scenario("A"))
    assert ship_config("c", "", 6.5).scenario == replace(scenario("C"), speed=6.5)
    own = ship_config("S1", "container", 0.0)
    assert isinstance(own.vessel, ContainerShip) and own.scenario == scenario("S1")


def test_the_libcosim_closed_loop_sails_as_the_python_loop_with_its_latency(tmp_path):
    """The controller FMU (built with command_delay 1) against the ship FMU (rhc.studies.cosim) in libcosim from
    the shipped system structure file: the commands of the Python loop with the same latency
    (``ExperimentConfig.command_delay``, libcosim's Jacobi master) on the same realisation, within the step's
    tolerance until a fallback only one side takes; the same roll RMS."""
    if find_compiler() is None:
        _unavailable("no C compiler found (cc, gcc or clang; or CC)")
    try:
        import libcosimpy  # noqa: F401
        import pythonfmu  # noqa: F401
    except ImportError:
        _unavailable("the closed loop needs pythonfmu and libcosimpy (pip install '.[fmu]')")
    from plant import seakeeping as sk
    from plant.hulls.interface import load_vessel
    from plant.scenarios import scenario
    from rhc.export.fmu import export_fmu
    from rhc.studies.cosim import build_ship_fmu, system_structure
    from rhc.studies.experiment import ExperimentConfig, Realisation

    shipped = Path(__file__).resolve().parents[1] / "docs" / "cosim" / "OspSystemStructure.xml"
    assert shipped.read_text() == system_structure("rhc.fmu", "RrsShip.fmu", "A", 0)
    # The hull named as rrs run --vessel names it, at a speed not the scenario's (the ship FMU's parameters).
    vessel, rudder = load_vessel("naval")
    # A budget no solve of these 160 steps reaches: with the default one a step at the hand-over's transient
    # can stop at the budget on one side only (rounding of 1e-14 decides), which parts the two runs.
    real = Realisation(ExperimentConfig(scenario=replace(scenario("A"), speed=6.5), vessel=vessel, rudder=rudder,
                                        duration=40.0, command_delay=1, iteration_budget=20000), 0)
    export_fmu(real.controller("rhc"), tmp_path / "rhc.fmu")
    build_ship_fmu(tmp_path)
    (tmp_path / "OspSystemStructure.xml").write_text(system_structure("rhc.fmu", "RrsShip.fmu", "A", 0,
                                                                      vessel="naval", speed=6.5))
    rec = SimpleNamespace(**{k: np.asarray(v) if isinstance(v, list) else v
                             for k, v in _libcosim("loop", str(tmp_path / "OspSystemStructure.xml"), "40.0").items()})
    late = real.controller("rhc")
    py = real.run_controller(late, "late", {"controller": "rhc"})
    # After libcosim's step k the controller has stepped on the measurement of sample k (the Python step at k)
    # and its command is the one the late Python loop applies at sample k + 1.
    fell_back = np.array([s == "fallback" for s in py.status[:rec.command.size]])
    assert not fell_back.any() and not rec.used_fallback.any() and rec.fallback_count == 0
    assert np.max(np.abs(rec.command[:-1] - py.command[1:rec.command.size])) <= TOLERANCE
    # The RMS over the RK4 grid, every point once (the step end counted by the next step), as the Python run
    # sums it: the trajectories agree to the commands' tolerance, the RMS to 1e-8 of itself.
    assert rec.roll_rms == pytest.approx(sk.rms(py.roll), rel=1e-6)
    # The recorded roll after each step is the true roll at that step's end, not the noisy measured one: within
    # 2e-5 rad, where the commands' 0.002 deg part the runs by up to 1e-6 rad and the roll sensor's noise is
    # 0.05 deg (8.7e-4 rad).
    periods = np.round((py.t - py.t[0]) / 0.25, 9)
    ends = py.roll[(periods >= 1) & (periods % 1 == 0)][:rec.roll.size]
    assert ends.size == rec.roll.size
    np.testing.assert_allclose(rec.roll, ends, rtol=0, atol=2e-5)
    assert late.telemetry.fallback_count == 0
