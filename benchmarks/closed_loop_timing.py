"""Closed-loop simulation speed (closed-loop issue): wall time of a 300 s RHC run (N = 10) in scenario A,
the open-loop reference and the identification phase, over 5 realisations. Goal: RHC run < 1 s.

Usage: python benchmarks/closed_loop_timing.py [--json PATH]
"""

import argparse
import json
import os
import time

import numpy as np

from rhc.studies.experiment import ExperimentConfig, Realisation


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--json", default="benchmarks/results/closed_loop_timing.json")
    args = p.parse_args()
    rows = []
    for seed in range(5):
        t0 = time.perf_counter()
        real = Realisation(ExperimentConfig(), seed)
        ident = time.perf_counter() - t0
        real.evaluate("open")
        real.evaluate("rhc")
        rows.append({"seed": seed, "identification_s": ident, "open_s": real.wall_time["open"],
                     "rhc_s": real.wall_time["rhc"]})
    rhc = np.array([r["rhc_s"] for r in rows])
    print("300 s closed loop, scenario A, RK4 at 0.05 s, controller every 0.25 s (1200 RHC steps, 6000 RK4 steps)")
    print(f"RHC N = 10 run: median {np.median(rhc):.3f} s, max {rhc.max():.3f} s (goal < 1 s); "
          f"open-loop reference {np.median([r['open_s'] for r in rows]):.3f} s; "
          f"identification incl. setup {np.median([r['identification_s'] for r in rows]):.3f} s")
    os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump({"rows": rows, "rhc_median_s": float(np.median(rhc))}, fh, indent=1)
    print(f"JSON in {os.path.abspath(args.json)}")


if __name__ == "__main__":
    main()
