"""The libcosim closed loop's system structure (rhc.studies.cosim): read back by an XML parser, and the ship
FMU's parameters checked before libcosim sees them. The closed loop itself runs in tests/test_export.py, which
builds the controller FMU it needs."""

import xml.etree.ElementTree as ET
from dataclasses import replace

import pytest

from plant.hulls.container import ContainerShip
from plant.scenarios import scenario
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
