"""Re-identification when the sea changes (issue: quartering and changing seas): case A, then the sea of case C
from ``--change-at`` s into a ``--duration`` s evaluation, same speed; 10 realisations.

Three RHCs (N = 10, load model) sail the same waves from the same hand-over, beside the open loop:

- ``never``: identified on A in the open loop, never re-identified (``rrs run ... --no-reidentify``);
- ``reidentifying``: the same, re-identifying with the loop closed (``rhc.adaptive.ReidentifyingRHC``);
- ``identified on C``: identified in the open loop on the sea after the change, from the start (the reference).

Goals: over the last 200 s the re-identifying RHC is within 3 points of roll RMS reduction of the one
identified on C, and better than the never re-identified one; the time from the change to the switch is at
most 90 s. ``--steady K`` also sails K steady case-A half hours (seeds 0..K-1) with the re-identifying RHC and
the never re-identified one, and counts the (false) switches and what they cost in roll.

Usage: python benchmarks/sea_change.py [--realisations 10] [--steady 12] [--quick] [--out DIR]
"""

import argparse
import json
import math
import os
import time

import numpy as np

from plant.scenarios import scenario
from rhc.adaptive import ReidentifyingRHC
from rhc.studies.engine import Engine, TaskFailure
from rhc.studies.experiment import ExperimentConfig, Realisation

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
LABELS = ("never", "reidentifying", "identified on C")


def task(args) -> dict:
    cfg, seed = args
    real = Realisation(cfg, seed)
    real.evaluate("open")
    real.run_controller(real.controller("rhc"), "never", {"controller": "rhc"})
    real.run_controller(ReidentifyingRHC(real.controller("rhc"), real.estimator()), "reidentifying",
                        {"controller": "rhc"})
    real.run_controller(real.controller_identified_after_change(), "identified on C", {"controller": "rhc"})
    out = {"seed": seed}
    for label in LABELS:
        m = real.measures(label)
        out[label] = {"after_change_pct": m.roll_rms_reduction_after_change_pct,
                      "whole_run_pct": m.roll_rms_reduction_pct, "bound_violations": m.bound_violations,
                      "fallbacks": m.fallbacks}
    m = real.measures("reidentifying")
    out["reidentifying"].update(switches=m.reidentifications, switch_after_change_s=m.reidentification_time)
    return out


def steady_task(args) -> dict:
    """A steady sea: the switches of the re-identifying RHC (all false) and both RHCs' roll RMS reduction."""
    cfg, seed = args
    real = Realisation(cfg, seed)
    real.evaluate("open")
    real.run_controller(real.controller("rhc"), "never", {"controller": "rhc"})
    ctrl = ReidentifyingRHC(real.controller("rhc"), real.estimator())
    real.run_controller(ctrl, "reidentifying", {"controller": "rhc"})
    return {"seed": seed, "switch_times_s": list(ctrl.switch_times),
            **{label: real.measures(label).roll_rms_reduction_pct for label in ("never", "reidentifying")}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="sea_change.py", description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=10, help="realisations, seeds 0.. (default 10)")
    p.add_argument("--duration", type=float, default=500.0, help="evaluation window in s (default 500)")
    p.add_argument("--change-at", type=float, default=200.0, help="the sea changes this many s in (default 200)")
    p.add_argument("--steady", type=int, default=12, help="steady case-A half hours for false switches (default 12)")
    p.add_argument("--quick", action="store_true", help="one realisation of 300 s, change at 150 s, and one "
                   "steady sea of 300 s (the test)")
    p.add_argument("--workers", type=int, default=None, help="local Dask workers (default: one per core)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.realisations < 1 or args.steady < 0:
        p.error("--realisations must be >= 1 and --steady >= 0")
    n, duration, change_at = (1, 300.0, 150.0) if args.quick else (args.realisations, args.duration, args.change_at)
    cfg = ExperimentConfig(duration=duration, change_to=scenario("C"), change_at=change_at)
    t0 = time.perf_counter()
    n_steady, steady_cfg = (1, ExperimentConfig(duration=300.0)) if args.quick else \
        (args.steady, ExperimentConfig(duration=1800.0))
    with Engine("none" if args.workers == 1 else "local", args.workers) as engine:
        outs = engine.map(task, [(cfg, seed) for seed in range(n)])
        steady = [o for o in engine.map(steady_task, [(steady_cfg, seed) for seed in range(n_steady)])
                  if not isinstance(o, TaskFailure)]
    failures = [o.error for o in outs if isinstance(o, TaskFailure)]
    rows = [o for o in outs if not isinstance(o, TaskFailure)]
    wall = time.perf_counter() - t0
    window = min(200.0, duration - change_at)
    print(f"Case A, then C from {change_at:g} s of {duration:g} s (same speed); roll RMS reduction over the last "
          f"{window:g} s against the open loop in the same waves; {len(rows)} realisation(s), {wall:.0f} s wall")
    print(f"{'seed':>4} | " + " | ".join(f"{label:>15}" for label in LABELS) + " | switches | after change [s]")
    for r in rows:
        sw = r["reidentifying"]["switch_after_change_s"]
        print(f"{r['seed']:>4} | " + " | ".join(f"{r[label]['after_change_pct']:15.1f}" for label in LABELS)
              + f" | {r['reidentifying']['switches']:>8} | {'none' if sw is None else f'{sw:.0f}':>15}")
    mean = {label: float(np.mean([r[label]["after_change_pct"] for r in rows])) for label in LABELS}
    times = [r["reidentifying"]["switch_after_change_s"] for r in rows]
    print("mean | " + " | ".join(f"{mean[label]:15.1f}" for label in LABELS))
    gap = mean["identified on C"] - mean["reidentifying"]
    gain = mean["reidentifying"] - mean["never"]
    switched = [t for t in times if t is not None]
    met = len(switched) == len(rows) and max(switched, default=math.inf) <= 90
    print(f"re-identifying vs identified on C: {gap:+.1f} points behind (goal <= 3: "
          f"{'met' if gap <= 3 else 'MISSED'}); vs never re-identified: {gain:+.1f} points (goal > 0: "
          f"{'met' if gain > 0 else 'MISSED'})")
    print(f"switch after the change in {len(switched)} of {len(rows)}: "
          + (f"median {np.median(switched):.0f} s, max {max(switched):.0f} s" if switched else "none")
          + f" (goal <= 90 s: {'met' if met else 'MISSED'})")
    if steady:
        false = [r for r in steady if r["switch_times_s"]]
        print(f"steady case A, {len(steady)} x {steady_cfg.duration:g} s: false switches in {len(false)} ("
              + ", ".join(f"seed {r['seed']} at {', '.join(f'{t:.0f}' for t in r['switch_times_s'])} s" for r in false)
              + f"); roll RMS reduction never / re-identifying {np.mean([r['never'] for r in steady]):.1f} / "
              f"{np.mean([r['reidentifying'] for r in steady]):.1f} %"
              + (f" (where it switched: {np.mean([r['never'] for r in false]):.1f} / "
                 f"{np.mean([r['reidentifying'] for r in false]):.1f} %)" if false else ""))
    violations = sum(r[label]["bound_violations"] for r in rows for label in LABELS)
    fallbacks = sum(r[label]["fallbacks"] for r in rows for label in LABELS)
    print(f"bound violations {violations}, fallbacks {fallbacks}, failures {len(failures)}")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "sea_change.json")
    with open(path, "w") as fh:
        json.dump({"duration_s": duration, "change_at_s": change_at, "rows": rows, "mean_after_change_pct": mean,
                   "switch_after_change_s": times, "steady": steady, "failures": failures, "wall_s": wall}, fh,
                  indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
