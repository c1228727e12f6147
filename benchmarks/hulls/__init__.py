"""Hulls that no default was chosen on, for ``benchmarks/hull_generality.py`` and the tests.

- ``opv70.OPV70``: a 70 m offshore patrol vessel written by a user against ``plant.hulls.interface.Vessel``
  from the documentation alone, kept as its owner wrote it (roll period 9.7 s at 7.7 m/s); the load order's rule was
  measured on it among others.
- ``FRIGATE``, ``PATROL_BOAT``, ``FRIGATE_120``: ``plant.hulls.LinearHull`` with other particulars: a 135 m
  frigate (roll period 12.8 s), a 35 m patrol boat (5.4 s) and a 120 m frigate, written for the benchmark
  (no published model).
- ``LinearHull()`` itself, the template's own 90 m hull (10.9 s).

``HULLS`` names them all for ``benchmarks/hull_generality.py``; ``HELD_OUT`` those no setting was chosen on.
"""

import math
import warnings

from plant.hulls import LinearHull

DEG = math.pi / 180.0

FRIGATE = LinearHull(name="frigate135", length=135.0, beam=16.0, draught=4.8, block_coefficient=0.48, GM=1.2,
                     KG=7.0, speed_range=(4.0, 13.0), max_angle=35 * DEG, max_rate=8 * DEG,
                     servo_time_constant=0.6, source="benchmarks/hulls: a 135 m frigate for the benchmark")
with warnings.catch_warnings():
    # Its 12 m/s top (Froude number 0.65) is past the displacement regressions on purpose: the benchmark's
    # fast small hull, whose settings are extrapolated; the template warns of exactly that.
    warnings.filterwarnings("ignore", message=r"LinearHull\.speed_range tops out", category=UserWarning)
    PATROL_BOAT = LinearHull(name="patrol35", length=35.0, beam=7.0, draught=1.9, block_coefficient=0.45, GM=1.3,
                             KG=3.2, speed_range=(3.0, 12.0), max_angle=30 * DEG, max_rate=15 * DEG,
                             servo_time_constant=0.2, source="benchmarks/hulls: a 35 m patrol boat for the benchmark")
FRIGATE_120 = LinearHull(name="frigate120", length=120.0, beam=14.8, draught=4.4, block_coefficient=0.50, GM=1.05,
                         KG=6.4, speed_range=(4.0, 13.0), roll_damping=0.06, max_angle=35 * DEG,
                         max_rate=6 * DEG, servo_time_constant=0.8,
                         source="benchmarks/hulls: a 120 m frigate for the benchmark (held out)")


def _naval():
    from plant.hulls.naval import NavalVessel

    return NavalVessel()


def _container():
    from plant.hulls.container import ContainerShip

    return ContainerShip()


def _opv():
    from benchmarks.hulls.opv70 import OPV70

    return OPV70()


#: name -> constructor of every hull of the benchmark.
HULLS = {
    "naval": _naval,
    "container": _container,
    "template": LinearHull,
    "frigate": lambda: FRIGATE,
    "opv": _opv,
    "patrol": lambda: PATROL_BOAT,
    "frigate120": lambda: FRIGATE_120,
}
#: The hulls no setting was chosen on.
HELD_OUT = ("patrol", "frigate120")


def parse_arguments(description: str, realisations: int, seed: int, quick: str, results: str, name: str, argv=None):
    """The options the hull benchmarks share, parsed: ``(args, hull names)`` (unknown hulls refused)."""
    import argparse

    p = argparse.ArgumentParser(description=description)
    p.add_argument("--realisations", type=int, default=realisations)
    p.add_argument("--seed", type=int, default=seed)
    p.add_argument("--duration", type=float, default=300.0, help="evaluation window in s")
    p.add_argument("--hulls", default=None, help="comma list of hulls (default all): " + ", ".join(HULLS))
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default="local")
    p.add_argument("--quick", action="store_true", help=quick)
    p.add_argument("--out", default=results, help=f"folder for {name}.json")
    a = p.parse_args(argv)
    names = list(HULLS) if a.hulls is None else a.hulls.split(",")
    unknown = set(names) - set(HULLS)
    if unknown:
        p.error(f"unknown hulls {sorted(unknown)}; choose from {', '.join(HULLS)}")
    return a, names
