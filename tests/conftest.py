import numpy as np
import pytest

from plant import NavalVessel, Rudder
from plant.units import DEG
from rhc import AugmentedModel

# A wave shaping filter of the size the identification gives in beam seas (slides page 21 figures).
AW_BEAM = np.array([[0.9663, 0.2458], [-0.2637, 0.9575]])


@pytest.fixture(scope="session")
def beam_model() -> AugmentedModel:
    return AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)


@pytest.fixture(scope="session")
def noise():
    Q = np.diag([1e-6, 1e-7, 1e-8, 1e-7, 1e-8, 1e-5, 1e-4])
    R = np.diag(np.array([0.05, 0.05, 0.05, 0.1]) * DEG) ** 2
    return Q, R
