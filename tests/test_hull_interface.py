"""The vessel interface (plant.hulls.interface): the protocol checked at run time, where the measures are taken
on a hull (its deck point), the hull's own rudder, the speeds a hull's model is valid for and the wave gain's
shape (loading a hull's file: tests/test_user_hull.py)."""

import math

import numpy as np
import pytest

from plant.hulls import LinearHull
from plant.hulls.interface import Vessel
from plant.scenarios import Scenario
from plant.sea.seaway import SeaState
from rhc.studies.experiment import ExperimentConfig


def test_the_deck_point_of_the_measures_is_the_hull_s_own():
    """The MII and the lateral force are measured where the hull says (its ``deck_point``), at the documented
    centreline point 5 m above the origin when it says nothing, and at the naval vessel's CG station (3.38 m
    aft of its origin) on the naval vessel; a malformed point is refused naming the member."""
    from dataclasses import replace

    from plant import NavalVessel
    from plant.hulls.interface import DECK_POINT, deck_point

    assert DECK_POINT == (0.0, -5.0)
    hull = LinearHull()
    sc = Scenario("own", SeaState(2.5, 8.0, math.radians(90.0)), 6.0)
    assert ExperimentConfig(vessel=hull, scenario=sc).deck_point == (0.0, -5.0)
    assert ExperimentConfig(vessel=NavalVessel()).deck_point == (-3.38, -5.0)

    assert ExperimentConfig(vessel=LinearHull(deck_point=(12.0, -9.5)), scenario=sc).deck_point == (12.0, -9.5)
    assert replace(ExperimentConfig(vessel=hull, scenario=sc), deck_point=(1, -2)).deck_point == (1.0, -2.0)

    class Bare:  # a protocol-only hull without the optional member, and one whose member is malformed
        pass

    assert deck_point(Bare()) == DECK_POINT
    bad = Bare()
    bad.deck_point = "bridge"
    with pytest.raises(ValueError, match=r"Bare.deck_point must be \(x, z\) in m, got 'bridge'"):
        deck_point(bad)
    for point in ((float("nan"), -5.0), (0.0, float("inf"))):
        bad.deck_point = point
        with pytest.raises(ValueError, match=r"Bare.deck_point must be finite \(x, z\) in m"):
            deck_point(bad)


def test_another_hull_s_rudder_is_refused_by_name_and_none_is_the_hull_s_own():
    """The naval vessel's ``Rudder()`` given to a ``LinearHull`` (whose methods read a ``TemplateRudder``) is
    refused where the package first meets it - the linearisation, the simulator, the wave loads - naming both
    kinds; None takes the hull's own, the same model as passing it."""
    from plant import Rudder, ShipSimulator
    from plant.hulls.interface import wave_gain
    from rhc.model import ship_load_model

    hull = LinearHull()
    want = r"rudder is a Rudder, not the template's kind \(TemplateRudder\): pass the rudder load_vessel returned"
    for call in (lambda r: ship_load_model(hull, r, 6.0, yaw=True), lambda r: ShipSimulator(hull, r, 6.0),
                 lambda r: wave_gain(hull, r, 6.0, 1.5, np.array([0.5]))):
        with pytest.raises(ValueError, match=want):
            call(Rudder())
        call(None)
    own = ship_load_model(hull, hull.default_rudder(), 6.0, yaw=True)
    for a, b in zip(ship_load_model(hull, None, 6.0, yaw=True), own, strict=True):
        np.testing.assert_array_equal(a, b)


def test_wave_gains_of_the_wrong_shape_or_values_are_named_as_such():
    """Through ``plant.hulls.interface.wave_gain``: a (2, n) array is a shape error, NaN and text are bad values;
    a (3, n) finite real array is taken, as complex."""
    from plant.hulls import LinearHull
    from plant.hulls.interface import wave_gain

    w = np.array([0.3, 0.6, 0.9])
    for bad, got in ((np.ones((2, 3)), "got shape (2, 3)"), (np.full((3, 3), np.nan), "got non-finite or "
                     "non-numeric values"), (np.full((3, 3), "x"), "got non-finite or non-numeric values")):
        class Bad(LinearHull):
            def wave_gain(self, rudder, speed, heading, omega, bad=bad):
                return bad

        with pytest.raises(ValueError) as exc:
            wave_gain(Bad(name="bad"), None, 6.0, 1.5, w)
        assert str(exc.value).endswith(got), str(exc.value)

    class Real(LinearHull):
        def wave_gain(self, rudder, speed, heading, omega):
            return np.ones((3, np.size(omega)))

    g = wave_gain(Real(name="real"), None, 6.0, 1.5, w)
    assert g.dtype == complex and np.all(g == 1.0)


def test_check_speed_takes_the_range_s_ends_and_nothing_beyond():
    from plant import NavalVessel
    from plant.hulls.interface import check_speed

    naval = NavalVessel()
    lo, hi = naval.speed_range
    assert (check_speed(naval, lo), check_speed(naval, hi)) == (lo, hi)
    for speed in (lo - 1e-9, hi + 1e-9, float("nan"), "fast"):
        with pytest.raises(ValueError, match=r"lies outside the naval model's validity range \[1.5, 8.74556\] m/s"):
            check_speed(naval, speed)


def test_the_vessel_protocol_can_be_checked_at_run_time():
    """``Vessel`` is a runtime-checkable protocol: ``isinstance`` tells a hull from what is not one."""
    from plant import NavalVessel

    assert isinstance(NavalVessel(), Vessel) and not isinstance(object(), Vessel)
