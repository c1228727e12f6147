import numpy as np
import pytest

from estimation import ar_companion
from plant import NavalVessel, Rudder
from plant.scenarios import scenario
from plant.sea.seaway import WaveRealisation
from plant.sea.wave_loads import WaveLoads
from plant.units import DEG
from rhc import AugmentedModel

# A wave shaping filter of the size the identification gives in beam seas (slides page 21 figures).
AW_BEAM = np.array([[0.9663, 0.2458], [-0.2637, 0.9575]])
# The AR(2) roll-load filter the identification gives in case A (about 1.3 rad/s).
AR_BEAM = np.array([1.68, -0.78])


@pytest.fixture(autouse=True)
def _help_width(monkeypatch):
    """argparse wraps ``--help`` at the terminal's width (``COLUMNS``), and textwrap breaks at hyphens: the
    tests that read a help text read it wrapped at 100 columns, whatever terminal runs the suite."""
    monkeypatch.setenv("COLUMNS", "100")


@pytest.fixture(scope="session", params=["slides", "load"])
def beam_model(request) -> AugmentedModel:
    """Both disturbance models (7 states each), so every controller test runs on each."""
    if request.param == "slides":
        return AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    return AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))


@pytest.fixture(scope="session")
def noise():
    Q = np.diag([1e-6, 1e-7, 1e-8, 1e-7, 1e-8, 1e-5, 1e-4])
    R = np.diag(np.array([0.05, 0.05, 0.05, 0.1]) * DEG) ** 2
    return Q, R


@pytest.fixture(scope="session")
def sea_a():
    """Case A's sea (realisation seed 7), its wave loads on the naval vessel, and the vessel: what the preview
    sensors observe."""
    sc = scenario("A")
    real = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(7))
    vessel = NavalVessel()
    return real, WaveLoads.for_vessel(vessel, Rudder(), real), vessel


def forecast_correlation(sensor, loads, restoring, leads, times):
    """Correlation, lead by lead, of a preview sensor's roll-moment forecasts with the true moment over
    ``restoring`` (the loads at the forecast's time plus its lead)."""
    pred, true = [], []
    for t in times:
        p = sensor.preview(t)
        pred.append(np.interp(leads, p.lead, p.roll, left=np.nan, right=np.nan))
        true.append(np.asarray(loads.forces(t + leads))[1] / restoring)
    pred, true = np.array(pred), np.array(true)
    return np.array([np.corrcoef(pred[:, j], true[:, j])[0, 1] for j in range(len(leads))])
