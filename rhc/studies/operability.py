"""Operability over headings, speeds and sea states (NATO STANAG 4154 general criteria [STANAG4154]).

A *cell* is one sailing condition: speed (kn), heading (deg from the stern: 0 following, 90 beam, 180 head
seas; 180-360 mirror 0-180) and an ITTC sea (``Hs``, mean period ``T1``). In each cell every controller
sails ``realisations`` realisations (``rhc.studies.experiment.Realisation``: open-loop identification, then
the evaluation window), designed for that speed: the hull is re-linearised, the comparators redesigned and
the thrust balances the resistance at the cell's speed. The cell's measures are the means over its
realisations:

- roll RMS (deg), the motion induced interruptions per minute at the deck point (``plant.seakeeping``),
- the RMS of the lateral specific force ``g sin(phi) - a_y`` at that point, in g,
- yaw RMS (deg) and the controller's bound violations.

A cell is *operable* with a controller when every criterion holds (``Criteria``: roll 4 deg RMS, lateral
acceleration 0.1 g RMS, MII 1 per minute by default). STANAG 4154 also limits pitch (1.5 deg RMS) and
vertical acceleration (0.2 g RMS), which this 4-DOF (surge, sway, roll, yaw) model cannot evaluate; they are
left out. A controller's operability is the weighted share of operable cells: headings weighted uniformly
or by a given heading distribution, speeds and sea states uniformly.

Each (cell, realisation) is one task with its own seed, ``SeedSequence(seed, spawn_key=(cell, realisation))``,
so the results do not depend on the engine or on the number of workers (``rhc.studies.engine``).

Sources: the ITTC spectrum [ITTC1978].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from plant import seakeeping as sk
from plant.hulls.naval import NavalVessel
from plant.scenarios import Scenario
from plant.sea.seaway import SeaState
from plant.units import DEG, KNOT, G, knots_to_ms, to_deg
from rhc.studies.engine import Engine, TaskFailure
from rhc.studies.experiment import CONTROLLERS, ExperimentConfig, Realisation

CELL_FIELDS = ("roll_rms_deg", "mii_per_min", "lateral_acc_rms_g", "yaw_rms_deg")


@dataclass(frozen=True)
class Criteria:
    """STANAG 4154 general operability limits that a 4-DOF model can evaluate."""

    roll_rms_deg: float = 4.0
    lateral_acc_rms_g: float = 0.1
    mii_per_min: float = 1.0

    def __post_init__(self) -> None:
        for name in ("roll_rms_deg", "lateral_acc_rms_g", "mii_per_min"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"criterion {name} must be a positive number, got {v!r}")

    def holds(self, cell: dict) -> bool:
        """Whether a cell's measures (``CELL_FIELDS``) meet every limit."""
        return (cell["roll_rms_deg"] <= self.roll_rms_deg and cell["lateral_acc_rms_g"] <= self.lateral_acc_rms_g
                and cell["mii_per_min"] <= self.mii_per_min)


def sailing_condition(speed_kn: float, heading_deg: float, hs: float, period: float, name: str | None = None,
                      vessel=None) -> Scenario:
    """A scenario from the terminal's units: speed in knots, heading in degrees from the stern.

    Parameters
    ----------
    speed_kn : float
        Ship speed (kn), within the hull's ``speed_range``.
    heading_deg : float
        Wave heading (deg from the stern: 0 following, 90 beam, 180 head seas).
    hs, period : float
        Significant wave height (m) and mean period T1 (s) of an ITTC sea.
    name : str, optional
        The scenario's name (default: the condition spelled out).
    vessel : plant.hulls.interface.Vessel, optional
        The hull whose speed range applies (default the naval vessel, the default hull everywhere).

    Raises
    ------
    ValueError
        If the speed lies outside the hull's range, the heading not in [0, 180] deg, or ``hs``/``period`` not
        positive.
    """
    speed_kn, heading_deg, hs, period = (float(v) for v in (speed_kn, heading_deg, hs, period))
    vessel = NavalVessel() if vessel is None else vessel
    lo, hi = vessel.speed_range
    if not (math.isfinite(speed_kn) and lo <= knots_to_ms(speed_kn) <= hi):
        raise ValueError(f"speed must be within the {vessel.name} model's speed range {lo / KNOT:.3g}-"
                         f"{hi / KNOT:.3g} kn ({lo:g}-{hi:g} m/s), got {speed_kn:g} kn")
    if not (0.0 <= heading_deg <= 180.0):
        raise ValueError(f"heading must be in [0, 180] deg from the stern (0 following, 180 head seas), "
                         f"got {heading_deg:g} deg")
    if not (math.isfinite(hs) and 0.0 < hs <= 20.0):
        raise ValueError(f"hs must be a significant wave height in (0, 20] m, got {hs:g} m")
    if not (math.isfinite(period) and 2.0 <= period <= 30.0):
        raise ValueError(f"period must be a mean wave period T1 in [2, 30] s, got {period:g} s")
    label = name or f"{speed_kn:g}kn-{heading_deg:g}deg-Hs{hs:g}-T{period:g}"
    return Scenario(label, SeaState(hs, period, heading_deg * DEG), knots_to_ms(speed_kn))


# The default speeds of a polar, as fractions of the hull's top speed (the naval vessel's 17 kn: 10, 12, 15, 17 kn).
SPEED_FRACTIONS = (0.6, 0.7, 0.88, 1.0)


def default_speeds(vessel) -> list[float]:
    """The polar's default speeds (kn): ``SPEED_FRACTIONS`` of the top of ``vessel.speed_range``, to 0.5 kn
    (the top rounded down), none below the bottom of the range."""
    lo, hi = (float(v) / KNOT for v in vessel.speed_range)
    speeds = [math.floor(2 * hi) / 2 if f == 1.0 else round(2 * f * hi) / 2 for f in SPEED_FRACTIONS]
    return sorted({max(s, math.ceil(2 * lo) / 2) for s in speeds})


def cell_seed(seed: int, cell: int, realisation: int) -> int:
    """The realisation seed of ``(cell, realisation)``: a ``SeedSequence`` child of the study ``seed``."""
    return int(np.random.SeedSequence(seed, spawn_key=(cell, realisation)).generate_state(1, dtype=np.uint64)[0])


def lateral_acceleration(state: np.ndarray, accel: np.ndarray, deck_point: tuple[float, float]) -> np.ndarray:
    """Lateral specific force ``g sin(phi) - a_y`` at ``deck_point`` (m/s^2): what a person there feels."""
    return sk.lateral_force_estimator(state, accel, deck_point, h=0.0)[0]


def _cell_task(args) -> dict:
    """One realisation of one cell: every controller's measures in display units."""
    cell, speed_kn, heading_deg, hs, period, realisation, seed, controllers, base = args
    sc = sailing_condition(speed_kn, heading_deg, hs, period, vessel=base.vessel)
    real = Realisation(replace(base, scenario=sc), seed)
    out = {}
    for name in controllers:
        res = real.evaluate(name)
        m = real.measures(name)
        out[name] = {"roll_rms_deg": float(to_deg(m.roll_rms)), "mii_per_min": m.mii_per_min,
                     "lateral_acc_rms_g": sk.rms(lateral_acceleration(res.state, res.accel, base.deck_point)) / G,
                     "yaw_rms_deg": float(to_deg(m.yaw_rms)), "bound_violations": m.bound_violations,
                     "fallbacks": m.fallbacks}
    return {"cell": cell, "realisation": realisation, "seed": seed, "runs": out}


def check_heading_weights(weights, headings: Sequence[float]) -> np.ndarray:
    """Heading weights normalised to sum 1 (``None``: uniform); one non-negative weight per heading."""
    if weights is None:
        return np.full(len(headings), 1.0 / len(headings))
    w = np.asarray(weights, dtype=float)
    if w.shape != (len(headings),) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"heading weights must be {len(headings)} non-negative numbers (one per heading) with a "
                         f"positive sum, got {weights!r}")
    return w / w.sum()


def check_grid(speeds_kn: Sequence[float], headings_deg: Sequence[float], hs: Sequence[float], period: float,
               heading_weights=None, vessel=None) -> np.ndarray:
    """Check every cell's condition (``sailing_condition`` on ``vessel``, default the naval vessel) and the
    heading weights; return the weights.

    Raises
    ------
    ValueError
        Naming the first bad speed, heading, wave height or period, or the weights.
    """
    if not (speeds_kn and headings_deg and hs):
        raise ValueError("speeds, headings and hs must each name at least one value")
    for s in speeds_kn:
        for h in headings_deg:
            for a in hs:
                sailing_condition(s, h, a, period, vessel=vessel)
    return check_heading_weights(heading_weights, headings_deg)


def run_operability(speeds_kn: Sequence[float], headings_deg: Sequence[float], hs: Sequence[float], period: float,
                    controllers: Sequence[str] = ("open", "rhc"), realisations: int = 3, seed: int = 0,
                    base: ExperimentConfig | None = None, criteria: Criteria | None = None,
                    heading_weights=None, engine: Engine | None = None, progress=None) -> dict:
    """Every cell's measures and operability per controller.

    The grid, the criteria and the seeds are described in the module docstring, shown below.

    Returns ``{"cells": [...], "operability_pct": {controller: %}, "failures": [...], "tasks": n}``; each
    cell entry has ``speed_kn``, ``heading_deg``, ``hs_m``, ``period_s``, ``controller``, the mean
    ``CELL_FIELDS`` over its realisations (``realisations`` says how many succeeded, ``seeds`` their seeds,
    ``cell_seed``), ``bound_violations``
    (summed) and ``operable``. A task that failed is listed in ``failures``; its cell is averaged over the
    others (or left out if none succeeded).
    """
    controllers = list(dict.fromkeys(controllers))
    unknown = [c for c in controllers if c not in CONTROLLERS]
    if unknown or not controllers:
        raise ValueError(f"controllers must be a list of {', '.join(CONTROLLERS)}, got {controllers!r}")
    if isinstance(realisations, bool) or not isinstance(realisations, int) or realisations < 1:
        raise ValueError(f"realisations must be a whole number >= 1, got {realisations!r}")
    base = base or ExperimentConfig()
    criteria = criteria or Criteria()
    weights = dict(zip(headings_deg, check_grid(speeds_kn, headings_deg, hs, period, heading_weights, base.vessel),
                       strict=True))
    grid = [(s, h, a) for a in hs for s in speeds_kn for h in headings_deg]
    tasks = [(c, s, h, a, period, r, cell_seed(seed, c, r), tuple(controllers), base)
             for c, (s, h, a) in enumerate(grid) for r in range(realisations)]
    if engine is None:
        with Engine("none") as eng:
            outs = eng.map(_cell_task, tasks, progress)
    else:
        outs = engine.map(_cell_task, tasks, progress)
    failures = [{"cell": t[0], "speed_kn": t[1], "heading_deg": t[2], "hs_m": t[3], "realisation": t[5],
                 "error": o.error} for t, o in zip(tasks, outs, strict=True) if isinstance(o, TaskFailure)]
    by_cell: dict = {}
    seeds: dict = {}
    for o in outs:
        if not isinstance(o, TaskFailure):
            by_cell.setdefault(o["cell"], []).append(o["runs"])
            seeds.setdefault(o["cell"], []).append(o["seed"])
    cells = []
    score = dict.fromkeys(controllers, 0.0)
    total = 0.0
    for c, (s, h, a) in enumerate(grid):
        runs = by_cell.get(c, [])
        if not runs:
            continue
        total += weights[h]
        for name in controllers:
            entry = {"speed_kn": float(s), "heading_deg": float(h), "hs_m": float(a), "period_s": float(period),
                     "controller": name, "realisations": len(runs), "seeds": seeds[c]}
            for f in CELL_FIELDS:
                entry[f] = float(np.mean([r[name][f] for r in runs]))
            entry["bound_violations"] = int(sum(r[name]["bound_violations"] for r in runs))
            entry["fallbacks"] = int(sum(r[name]["fallbacks"] for r in runs))
            entry["operable"] = criteria.holds(entry)
            score[name] += weights[h] * entry["operable"]
            cells.append(entry)
    pct = {name: (float(100.0 * score[name] / total) if total > 0 else None) for name in controllers}
    return {"cells": cells, "operability_pct": pct, "failures": failures, "tasks": len(tasks)}
