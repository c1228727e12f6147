"""Closed-loop simulation speed (closed-loop issue): wall time of a 300 s RHC run (N = 10) in scenario A beside
the open-loop reference and the identification phase, over 5 realisations; goal: RHC run < 1 s.

Usage: python benchmarks/closed_loop_timing.py [--realisations 5] [--quick] [--out DIR]
"""

import argparse
import json
import os
import time

import numpy as np

from rhc.studies.experiment import ExperimentConfig, Realisation

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="closed_loop_timing.py", description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=5, help="realisations, seeds 0.. (default 5)")
    p.add_argument("--quick", action="store_true", help="one realisation (what the test runs)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.realisations < 1:
        p.error("--realisations must be >= 1")
    n = 1 if args.quick else args.realisations
    rows = []
    for seed in range(n):
        t0 = time.perf_counter()
        real = Realisation(ExperimentConfig(), seed)
        ident = time.perf_counter() - t0
        real.evaluate("open")
        real.evaluate("rhc")
        rows.append({"seed": seed, "identification_s": ident, "open_s": real.wall_time["open"],
                     "rhc_s": real.wall_time["rhc"]})
    rhc = np.array([r["rhc_s"] for r in rows])
    op = float(np.median([r["open_s"] for r in rows]))
    cfg = ExperimentConfig()
    print(f"{cfg.duration:g} s closed loop, scenario A, RK4 at {cfg.dt:g} s, controller every {cfg.Ts:g} s "
          f"({round(cfg.duration / cfg.Ts)} RHC steps, {round(cfg.duration / cfg.dt)} RK4 steps)")
    print(f"RHC N = 10 run: median {np.median(rhc):.3f} s, max {rhc.max():.3f} s (goal < 1 s: "
          f"{'met' if rhc.max() < 1 else 'MISSED'}); open-loop reference {op:.3f} s (RHC / open "
          f"{np.median(rhc) / op:.2f}); identification incl. setup "
          f"{np.median([r['identification_s'] for r in rows]):.3f} s")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "closed_loop_timing.json")
    with open(path, "w") as fh:
        json.dump({"rows": rows, "rhc_median_s": float(np.median(rhc))}, fh, indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
