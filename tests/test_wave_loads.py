"""Wave-excitation loads (plant.sea.wave_loads): a realisation's loads by force superposition, summed here
component by component, and the sea change that switches from one sea's loads to another's."""

import dataclasses

import numpy as np
import pytest

from plant import NavalVessel, Rudder
from plant.hulls.container import ContainerShip
from plant.hulls.interface import wave_gain
from plant.scenarios import scenario
from plant.sea.seaway import WaveRealisation
from plant.sea.wave_loads import SeaChange, WaveLoads


def _direct(real, gain, t):
    """``F(t) = sum_i |F_i| zeta_i cos(we_i t + arg F_i + eps_i)``, one component at a time."""
    out = np.zeros((gain.shape[0], t.size))
    for i in range(real.omega.size):
        out += np.abs(gain[:, i:i + 1]) * real.amplitude[i] * np.cos(
            real.omega_e[i] * t + np.angle(gain[:, i:i + 1]) + real.phase[i])
    return out


@pytest.mark.parametrize("vessel, name", [(NavalVessel(), "A"), (ContainerShip(), "S1")])
def test_a_realisations_loads_are_the_sum_of_each_components_force(vessel, name):
    """Sway force, roll and yaw moment: each component's force per metre of amplitude (the hull's wave_gain at
    its frequency, speed and heading) times its amplitude, at its encounter frequency and phase, to 1e-9 of
    the largest load; the naval vessel's ``from_realisation`` (its RAO table) is its ``for_vessel``."""
    sc = scenario(name)
    real = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(5), 60)
    rudder = vessel.default_rudder()
    loads = WaveLoads.for_vessel(vessel, rudder, real)
    gain = wave_gain(vessel, rudder, sc.speed, sc.sea.heading, real.omega)
    np.testing.assert_array_equal(loads.gain, gain)
    t = np.linspace(100.0, 160.0, 241)
    want = _direct(real, gain, t)
    np.testing.assert_allclose(loads.forces(t), want, rtol=0, atol=1e-9 * np.abs(want).max())
    if name == "A":
        np.testing.assert_allclose(WaveLoads.from_realisation(real).gain, gain, rtol=1e-12)


def test_sea_change_switches_loads_at_the_given_time():
    """Before ``t_change`` the first sea's loads, from that very instant on the second's (the grid holds 50.0
    exactly); a sea change has no single realisation to superpose at the output."""
    a, c = scenario("A"), scenario("C")
    before = WaveLoads.from_realisation(WaveRealisation.sample(a.sea, a.speed, 1, 200))
    after = WaveLoads.from_realisation(WaveRealisation.sample(c.sea, c.speed, 2, 200))
    t = np.linspace(0.0, 100.0, 401)
    assert 50.0 in t
    f = SeaChange(before, after, 50.0).forces(t)
    scale = np.abs(f).max()
    np.testing.assert_allclose(f[:, t < 50], before.forces(t[t < 50]), rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(f[:, t >= 50], after.forces(t[t >= 50]), rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(SeaChange(before, after, 50.0).forces(50.0), after.forces(50.0))
    assert np.abs(before.forces(50.0) - after.forces(50.0)).max() > 0.01 * scale
    assert np.abs(before.forces(t[t >= 50]) - f[:, t >= 50]).max() > 0.1 * scale  # the seas do differ
    with pytest.raises(ValueError, match="wave_input='force'"):
        SeaChange(before, after, 50.0).realisation  # noqa: B018
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match="t_change must be a finite time in s"):
            SeaChange(before, after, bad)


def test_the_loads_a_realisation_shares_cannot_be_changed_under_it():
    """Every controller of a realisation sails the same WaveLoads (and a simulator caches their series), so
    they are frozen: assigning to one raises, for a sea change too."""
    sc = scenario("A")
    real = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(2), 50)
    loads = WaveLoads.for_vessel(NavalVessel(), Rudder(), real)
    with pytest.raises(dataclasses.FrozenInstanceError):
        loads.gain = loads.gain * 2
    change = SeaChange(loads, loads, 100.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        change.t_change = 50.0


def test_wave_loads_time_series_match_component_sum():
    sc = scenario("C")
    r = WaveRealisation.sample(sc.sea, sc.speed, 2)
    loads = WaveLoads.from_realisation(r)
    t = np.array([0.0, 13.7, 250.05])
    direct = np.array([[np.sum(np.abs(loads.gain[d] * r.amplitude)
                               * np.cos(r.omega_e * tk + np.angle(loads.gain[d]) + r.phase)) for tk in t]
                       for d in range(3)])
    np.testing.assert_allclose(loads.forces(t), direct, rtol=1e-9, atol=1e-6)
