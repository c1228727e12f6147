"""The ship side of the world: hull, rudder, steering machinery, seaway, sensors and simulation."""

from plant.linearize import linear_matrices, linearize, load_matrix, rudder_to_roll, thesis_rudder_to_roll
from plant.rudder import Rudder, RudderMachinery
from plant.scenarios import SCENARIOS, SERVICE_SPEED, Scenario, ThesisCase, scenario, thesis_grid
from plant.seaway import SeaState, WaveRealisation, encounter_frequency, harmonic_sum
from plant.sensors import Sensors
from plant.simulation import ShipSimulator, SimulationResult
from plant.spectra import ittc_spectrum, jonswap_spectrum, pierson_moskowitz_spectrum, spectral_moment
from plant.vessel import NavalVessel, PropellerThrust
from plant.wave_loads import ForceRAO, WaveLoads, load_force_rao
from plant.wave_response import (
    encounter_roll_spectrum,
    motion_gain,
    roll_disturbance,
    roll_response_operator,
    roll_variance,
)

__all__ = [
    "ForceRAO", "NavalVessel", "PropellerThrust", "Rudder", "RudderMachinery", "SCENARIOS", "SERVICE_SPEED",
    "Scenario", "SeaState", "Sensors", "ShipSimulator", "SimulationResult",
    "ThesisCase", "WaveLoads", "WaveRealisation", "encounter_frequency",
    "encounter_roll_spectrum", "harmonic_sum", "ittc_spectrum", "jonswap_spectrum", "linear_matrices",
    "linearize", "load_force_rao", "load_matrix", "motion_gain", "pierson_moskowitz_spectrum", "roll_disturbance",
    "roll_response_operator", "roll_variance", "rudder_to_roll", "scenario", "spectral_moment",
    "thesis_grid", "thesis_rudder_to_roll",
]
