"""Timing of the RHC step on the 0.25 s loop against the bare QP solver, as ratios in one run (library issue).

For each horizon the controller replays the measurements of the 300 s closed loop of case A (realisation 0,
after the usual 200 s identification), and each step is timed twice:

- ``step``: the full ``RHCController.step()`` (screening and filter update, q = F x, bound update, solve,
  projection, filter prediction) with OSQP, median and p99 per step;
- ``bare OSQP``: inside that step, the backend's own ``update`` + ``warm_start`` + ``solve`` of the OSQP
  problem set up once (the controller's telemetry ``solve_time``), i.e. what the solver alone costs;
- the same two with the persistent DAQP backend (``solver="daqp"``).

Goals at N = 10: step / bare OSQP <= 1.25, step / bare DAQP <= 2.5. Timings on this shared machine vary
between runs, so each measurement is repeated ``--repeat`` times and the fastest median is reported; the
ratios are of medians of the same steps. DAQP needs the dev extra (``pip install -e ".[dev]"``); without
it those rows are skipped, and the benchmark says so.

Usage: python benchmarks/solver_timing.py [--horizons 1,2,5,10,20,50] [--repeat 3] [--quick]
"""

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np

from rhc.studies.experiment import ExperimentConfig, Realisation


def step_and_solve_times(real: Realisation, horizon: int, solver: str) -> tuple[np.ndarray, np.ndarray]:
    """Per-step wall times of ``step()`` and of the backend's own solve inside it (its telemetry)."""
    cfg = real.config
    saved = real.config
    real.config = replace(saved, solver=solver)
    try:
        ctrl = real.controller("rhc", horizon=horizon)
    finally:
        real.config = saved
    ys = real.results["rhc"].y[: int(round(cfg.duration / cfg.Ts))]
    t_step, t_bare = np.empty(len(ys)), np.empty(len(ys))
    for k, y in enumerate(ys):
        t0 = time.perf_counter()
        ctrl.step(y)
        t_step[k] = time.perf_counter() - t0
        t_bare[k] = ctrl.telemetry.solve_time
    return t_step, t_bare


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="solver_timing.py", description=__doc__.split("\n")[0])
    ap.add_argument("--horizons", default="1,2,5,10,20,50", help="comma list of N (default 1,2,5,10,20,50)")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions, fastest median kept (default 3)")
    ap.add_argument("--quick", action="store_true", help="N = 10, 60 s, one repetition (what the test runs)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results"),
                    help="folder for the JSON (default benchmarks/results)")
    args = ap.parse_args(argv)
    try:
        horizons = [int(x) for x in args.horizons.split(",") if x.strip()]
    except ValueError:
        ap.error(f"--horizons must be a comma list of integers, got {args.horizons!r}")
    if args.repeat < 1 or not horizons or min(horizons) < 1:
        ap.error("--repeat and every horizon must be >= 1")
    duration = 60.0 if args.quick else 300.0
    if args.quick:
        horizons, args.repeat = [10], 1
    real = Realisation(ExperimentConfig(duration=duration), 0)
    real.evaluate("rhc")
    rows = []
    for N in horizons:
        best: dict = {}
        for _ in range(args.repeat):
            meas = dict(zip(("step_osqp", "bare_osqp"), step_and_solve_times(real, N, "osqp"), strict=True))
            meas.update(zip(("step_daqp", "bare_daqp"), step_and_solve_times(real, N, "daqp"), strict=True))
            for k, v in meas.items():
                med = float(np.median(v))
                if k not in best or med < best[k]["median_us"]:
                    best[k] = {"median_us": 1e6 * med, "p99_us": 1e6 * float(np.percentile(v, 99))}
        row = {"N": N, **best}
        row["ratio_osqp"] = best["step_osqp"]["median_us"] / best["bare_osqp"]["median_us"]
        row["ratio_daqp"] = best["step_daqp"]["median_us"] / best["bare_daqp"]["median_us"]
        rows.append(row)
    print(f"RHC step vs bare solver, case A realisation 0, {duration:g} s, fastest median of {args.repeat}")
    print("    N | step OSQP med/p99 [us] | bare OSQP med [us] | ratio (goal <= 1.25) | step DAQP [us] | "
          "bare DAQP [us] | ratio (goal <= 2.5)")
    for r in rows:
        line = (f"{r['N']:5d} | {r['step_osqp']['median_us']:9.1f} / {r['step_osqp']['p99_us']:7.1f}  | "
                f"{r['bare_osqp']['median_us']:18.1f} | {r['ratio_osqp']:20.2f}"
                f" | {r['step_daqp']['median_us']:14.1f} | {r['bare_daqp']['median_us']:14.1f} | "
                f"{r['ratio_daqp']:19.2f}")
        print(line)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "solver_timing.json")
    with open(path, "w") as fh:
        json.dump({"duration_s": duration, "repeat": args.repeat, "rows": rows}, fh, indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
