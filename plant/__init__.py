"""The ship side of the world: hull, rudder, steering machinery, seaway, sensors and simulation.

- ``plant.hulls``: the vessel interface (``interface``), the checks a hull must pass (``checks``), the
  linearisation of any hull (``linearize``), and one module per hull: the naval vessel with its force RAO table
  (``naval``, ``data/``), the container ship (``container``) and the template a user's hull builds on
  (``template``);
- ``plant.sea``: wave spectra, sea states and their realisations, the encounter frequency, the wave loads on
  a hull and its linear wave response;
- ``plant.sensors``: the motion sensors, the preview record a controller receives, the preview sensors and
  the wave radar;
- at the top: the rudder and steering machinery, units, scenarios, seakeeping measures and the simulator.

The vessel interface, the linearisation of any hull, the steering machinery, sensors and units are imported at
once (the controller library needs them); the hulls themselves (``NavalVessel``, ``ContainerShip``), the
seaway, wave loads, scenarios and the simulator are loaded on first use (PEP 562), so that a control loop
importing ``rhc`` loads no hull's simulation code.
"""

import importlib

from plant.hulls.interface import Vessel, load_vessel
from plant.hulls.linearize import (
    lateral_model,
    linear_matrices,
    linearize,
    load_matrix,
    rudder_to_roll,
    thesis_rudder_to_roll,
)
from plant.rudder import Rudder, RudderMachinery
from plant.sensors.motion import Sensors
from plant.sensors.preview import Preview

_NAMES = {
    "ContainerRudder": "plant.hulls.container",
    "LinearHull": "plant.hulls.template",
    "TemplateRudder": "plant.hulls.template",
    "roll_gyradius_for_period": "plant.hulls.template",
    "ContainerShip": "plant.hulls.container",
    "NavalVessel": "plant.hulls.naval",
    "PropellerThrust": "plant.hulls.naval",
    "check_vessel": "plant.hulls.checks",
    "ForceRAO": "plant.hulls.naval",
    "SCENARIOS": "plant.scenarios",
    "SERVICE_SPEED": "plant.scenarios",
    "Scenario": "plant.scenarios",
    "SeaState": "plant.sea.seaway",
    "ShipSimulator": "plant.simulation",
    "SimulationResult": "plant.simulation",
    "ThesisCase": "plant.scenarios",
    "WaveLoads": "plant.sea.wave_loads",
    "WaveRealisation": "plant.sea.seaway",
    "encounter_frequency": "plant.sea.seaway",
    "ExactPreview": "plant.sensors.preview_sensors",
    "PreviewFaults": "plant.sensors.preview_sensors",
    "SurrogatePreview": "plant.sensors.preview_sensors",
    "RadarPreview": "plant.sensors.wave_radar",
    "encounter_roll_spectrum": "plant.sea.wave_response",
    "harmonic_sum": "plant.sea.seaway",
    "ittc_spectrum": "plant.sea.spectra",
    "jonswap_spectrum": "plant.sea.spectra",
    "load_force_rao": "plant.hulls.naval",
    "motion_gain": "plant.sea.wave_response",
    "pierson_moskowitz_spectrum": "plant.sea.spectra",
    "roll_disturbance": "plant.sea.wave_response",
    "roll_response_operator": "plant.sea.wave_response",
    "roll_variance": "plant.sea.wave_response",
    "scenario": "plant.scenarios",
    "spectral_moment": "plant.sea.spectra",
    "thesis_grid": "plant.scenarios",
}

__all__ = [
    "check_vessel", "ContainerRudder", "ContainerShip", "encounter_frequency", "encounter_roll_spectrum",
    "ExactPreview", "Preview", "PreviewFaults", "RadarPreview", "SurrogatePreview",
    "ForceRAO", "harmonic_sum", "ittc_spectrum", "jonswap_spectrum", "lateral_model", "linear_matrices",
    "linearize", "LinearHull", "load_force_rao", "load_matrix", "load_vessel", "motion_gain", "NavalVessel",
    "pierson_moskowitz_spectrum", "PropellerThrust", "roll_disturbance", "roll_gyradius_for_period",
    "roll_response_operator", "roll_variance",
    "Rudder", "rudder_to_roll", "RudderMachinery", "Scenario", "scenario", "SCENARIOS", "SeaState", "Sensors",
    "SERVICE_SPEED", "ShipSimulator", "SimulationResult", "spectral_moment", "TemplateRudder", "thesis_grid",
    "thesis_rudder_to_roll",
    "ThesisCase", "Vessel", "WaveLoads", "WaveRealisation",
]


def __getattr__(name: str):
    if name in _NAMES:
        value = getattr(importlib.import_module(_NAMES[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'plant' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_NAMES))
