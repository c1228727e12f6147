"""``rrs operability``: the operability polar over speeds, headings and sea states
(``rhc.studies.operability``).

Sources: [STANAG4154].
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

from plant.units import knots_to_ms
from rhc.studies.cli.options import (
    CONTROLLER_HELP,
    _base_config,
    _check_hull,
    _choices_list,
    _config_block,
    _engine,
    _floats,
    _Formatter,
    _headings,
    _positive,
    add_common,
    add_disturbance,
    add_preview,
)
from rhc.studies.cli.output import _exit_status, _progress, _report_failures, _warn_few, _write_json
from rhc.studies.experiment import CONTROLLERS


def cmd_operability(args, argv) -> int:
    from plant.hulls.interface import load_vessel
    from rhc.studies import figures
    from rhc.studies.operability import Criteria, check_grid, check_heading_weights, default_speeds, run_operability

    if args.speeds is None:
        args.speeds = default_speeds(load_vessel(args.vessel)[0])
    base = _base_config(args)
    if args.rudder_area:
        base = replace(base, rudder=replace(base.rudder, area=args.rudder_area))
    criteria = Criteria(args.roll_limit, args.lateral_acc_limit, args.mii_limit)
    # Before the cluster starts: every cell's sea and speed, and the weights (one per heading).
    check_grid(args.speeds, args.headings, args.hs, args.period, vessel=base.vessel)
    _check_hull(args, base.vessel, base.rudder, [knots_to_ms(s) for s in args.speeds])
    _warn_few(args.realisations)
    try:
        check_heading_weights(args.heading_weights, args.headings)
    except ValueError as exc:
        raise ValueError(f"--heading-weights: {exc}") from None
    n_tasks = len(args.speeds) * len(args.headings) * len(args.hs) * args.realisations
    t0 = time.perf_counter()
    with _engine(args) as engine:
        out = run_operability(args.speeds, args.headings, args.hs, args.period, args.controllers, args.realisations,
                              args.seed, base, criteria, args.heading_weights, engine, _progress(n_tasks, "task"))
        n_workers = engine.n_workers
    wall = time.perf_counter() - t0
    _report_failures(out["failures"])
    runs = n_tasks * len(args.controllers)
    print(f"Operability: {len(args.speeds)} speeds x {len(args.headings)} headings x {len(args.hs)} seas (T1 "
          f"{args.period:g} s) x {len(args.controllers)} controllers x {args.realisations} realisations = {runs} runs "
          f"of {args.duration:g} s; {wall:.1f} s wall on {n_workers} worker(s) ({engine.name})")
    print(f"Criteria (NATO STANAG 4154, general): roll {criteria.roll_rms_deg:g} deg RMS, lateral acceleration "
          f"{criteria.lateral_acc_rms_g:g} g RMS, MII {criteria.mii_per_min:g}/min (pitch and vertical acceleration: "
          f"not evaluated by a 4-DOF model)")
    cells = out["cells"]
    for hs in args.hs:
        for ctrl in args.controllers:
            print(f"\nHs {hs:g} m, {ctrl}: roll RMS [deg] per speed (rows, kn) and heading (columns, deg); "
                  f"* = operable")
            print("  kn  | " + " ".join(f"{h:>6g}" for h in args.headings))
            for speed in args.speeds:
                row = {c["heading_deg"]: c for c in cells if c["controller"] == ctrl and c["hs_m"] == hs
                       and c["speed_kn"] == speed}
                print(f"{speed:5g} | " + " ".join(
                    (f"{row[h]['roll_rms_deg']:5.2f}" + ("*" if row[h]["operable"] else " ")) if h in row
                    else "  n/a " for h in args.headings))
    print("\nOperability [%] (" + ("headings weighted as given" if args.heading_weights else
                                    "headings weighted uniformly") + "): "
          + ", ".join(f"{k} {v:.1f}" if v is not None else f"{k} n/a" for k, v in out["operability_pct"].items()))
    rhc_viol = sum(c["bound_violations"] for c in cells if c["controller"] == "rhc")
    if "rhc" in args.controllers:
        print(f"RHC bound violations over all cells: {rhc_viol}")
    png = os.path.join(args.out, "operability_polar.png")
    if cells:
        figures.operability_polar(cells, png, criteria.roll_rms_deg)
        print(f"Figure in {os.path.abspath(png)}")
    _write_json(args.json, {"config": _config_block(args, base, argv, speeds_kn=args.speeds,
                                                    headings_deg=args.headings, hs_m=args.hs,
                                                    period_s=args.period, controllers=list(args.controllers),
                                                    heading_weights=args.heading_weights,
                                                    criteria={"roll_rms_deg": criteria.roll_rms_deg,
                                                              "lateral_acc_rms_g": criteria.lateral_acc_rms_g,
                                                              "mii_per_min": criteria.mii_per_min},
                                                    wall_s=wall),
                            "engine": engine.name, "cells": cells, "operability_pct": out["operability_pct"],
                            "failures": out["failures"]})
    return _exit_status(out["failures"], n_tasks, "task")



def add_parser(sub, own: dict) -> None:
    """Add this subcommand's parser to ``sub`` (``own``: the usage line's name, for a wrapping script)."""
    op = sub.add_parser("operability", help="operability polar over speeds, headings and sea states",
                        formatter_class=_Formatter, epilog=f"{CONTROLLER_HELP}.", **own)
    op.add_argument("--speeds", "--speed", type=_floats, default=None,
                    help="comma list of speeds in kn, within the hull's speed range ('rrs vessels'); default 60, "
                         "70, 88 and 100 %% of the hull's top speed, to 0.5 kn (the naval vessel: 10,12,15,17)")
    op.add_argument("--headings", "--heading", type=_headings, default=_headings("0:180:15"),
                    help="headings in deg from the stern: START:STOP:STEP (inclusive) or a comma list "
                         "(default: 0:180:15)")
    op.add_argument("--hs", type=_floats, default=[1.5, 2.5, 4.0], help="comma list of significant wave heights in m")
    op.add_argument("--period", type=_positive, default=7.5, help="mean wave period T1 in s")
    op.add_argument("--controllers", type=_choices_list(CONTROLLERS), default=["open", "rhc", "double-notch"],
                    help="comma list of " + ", ".join(CONTROLLERS))
    op.add_argument("--heading-weights", type=_floats, default=None,
                    help="comma list of heading probabilities, one per heading (default: uniform)")
    op.add_argument("--roll-limit", type=_positive, default=4.0, help="roll RMS criterion in deg")
    op.add_argument("--lateral-acc-limit", type=_positive, default=0.1, help="lateral acceleration RMS criterion in g")
    op.add_argument("--mii-limit", type=_positive, default=1.0, help="MII criterion per minute")
    add_common(op, 3)
    add_disturbance(op, False)
    add_preview(op)
