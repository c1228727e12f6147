"""Operability polar on the Dask engine: wall time of the full polar and the speed-up from 1 to 2 workers.

Goals (operability issue): a polar of 4 speeds x 13 headings x 1 sea x (open, rhc) x 3 realisations x
300 s (312 runs) in <= 4 min on this 2-core machine, and a speed-up from 1 to 2 local workers >= 1.7x.

The speed-up is measured in one run on the same subset of cells (one speed, all 13 headings, two
realisations: 26 tasks): first on a one-worker ``LocalCluster``, then on a two-worker one, so both pay the
same cluster start-up and serialisation; the results must be identical (the cells are seeded,
``rhc.studies.operability``). Beside it, the machine's own ceiling: the same two engines on a pure-Python
loop (no memory traffic, no numpy), which on this VM's two cores scales by about 1.7x, not 2x. Then the full
polar runs on the default engine (one worker per core) and its wall time is set against the goal.

Usage: python benchmarks/operability_scaling.py [--quick] [--skip-full] [--out DIR]
"""

import argparse
import json
import os
import time

from rhc.studies.engine import Engine
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.operability import run_operability

SPEEDS, HEADINGS, HS, PERIOD = [10.0, 12.0, 15.0, 17.0], [15.0 * k for k in range(13)], [2.5], 7.5


def spin(n: int) -> int:
    """CPU-bound pure Python (the ceiling of the speed-up)."""
    s = 0
    for i in range(n):
        s += i
    return s


def ceiling(n_tasks: int, n: int) -> tuple[float, float]:
    times = []
    for workers in (1, 2):
        with Engine("local", workers) as engine:
            t0 = time.perf_counter()
            engine.map(spin, [n] * n_tasks)
            times.append(time.perf_counter() - t0)
    return times[0], times[1]


def timed(workers: int, speeds, headings, realisations: int, base: ExperimentConfig) -> tuple[float, dict]:
    t0 = time.perf_counter()
    with Engine("local", workers) as engine:
        out = run_operability(speeds, headings, HS, PERIOD, ("open", "rhc"), realisations, 0, base, engine=engine)
    return time.perf_counter() - t0, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="operability_scaling.py", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="2 headings x 1 realisation x 60 s for the speed-up, no full polar (what the test runs)")
    ap.add_argument("--skip-full", action="store_true", help="measure the speed-up only")
    ap.add_argument("--subset", type=int, default=13, help="headings of the speed-up measurement (default 13)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results"),
                    help="folder for the JSON (default benchmarks/results)")
    args = ap.parse_args(argv)
    if not 1 <= args.subset <= 13:
        ap.error("--subset must be in 1..13")
    full = ExperimentConfig(duration=300.0)
    short = ExperimentConfig(duration=60.0, identification_time=60.0)
    sub_base, sub_headings, sub_real = (short, HEADINGS[:2], 1) if args.quick else (full, HEADINGS[:args.subset], 2)
    c1, c2 = ceiling(4, 10**5) if args.quick else ceiling(8, 2 * 10**7)
    print(f"Machine ceiling (pure-Python loop, same engine): 1 worker {c1:.1f} s, 2 workers {c2:.1f} s -> "
          f"{c1 / c2:.2f}x")
    t1, out1 = timed(1, SPEEDS[:1], sub_headings, sub_real, sub_base)
    t2, out2 = timed(2, SPEEDS[:1], sub_headings, sub_real, sub_base)
    same = out1 == out2
    speedup = t1 / t2
    n_sub = len(sub_headings) * sub_real
    print(f"Speed-up, {n_sub} tasks (1 speed x {len(sub_headings)} headings x {sub_real} realisation(s), open + rhc, "
          f"{sub_base.duration:g} s): 1 worker {t1:.1f} s, 2 workers {t2:.1f} s -> {speedup:.2f}x (goal >= 1.7x); "
          f"identical results: {same}")
    result = {"speedup": {"tasks": n_sub, "one_worker_s": t1, "two_workers_s": t2, "ratio": speedup,
                          "goal": 1.7, "identical": same, "machine_ceiling_ratio": c1 / c2}}
    if not (args.quick or args.skip_full):
        t, out = timed(os.cpu_count() or 1, SPEEDS, HEADINGS, 3, full)
        runs = len(SPEEDS) * len(HEADINGS) * len(HS) * 2 * 3
        viol = sum(c["bound_violations"] for c in out["cells"] if c["controller"] == "rhc")
        print(f"Full polar: {runs} runs of 300 s in {t:.0f} s on {os.cpu_count()} worker(s) (goal <= 240 s: "
              f"{'met' if t <= 240 else 'MISSED'}); operability {out['operability_pct']}; RHC bound violations "
              f"{viol}; failures {len(out['failures'])}")
        result["full"] = {"runs": runs, "wall_s": t, "goal_s": 240, "operability_pct": out["operability_pct"],
                          "rhc_bound_violations": viol, "failures": out["failures"], "cells": out["cells"]}
    if speedup < 1.7:
        print("speed-up goal MISSED")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "operability_scaling.json")
    with open(path, "w") as fh:
        json.dump(result, fh, indent=1)
    print(f"JSON in {path}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
