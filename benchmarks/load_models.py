"""The RHC's load model with and without the wave yaw moment, and the per-sea choice between them (the default,
``yaw_load="auto"``): cases A, B and C, 20 realisations (seeds 0-19), N = 10.

Prints the mean roll RMS and MII reductions of the RHC with the roll-only load model, with the roll and yaw
loads always, and with the identification's choice (and how often it chose the yaw moment), beside the
open loop in the same waves; writes JSON.

Usage: python benchmarks/load_models.py [--realisations 20] [--scenarios A,B,C] [--quick] [--out DIR]
"""

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np

from rhc.studies.engine import Engine
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.runner import run_study

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
VARIANTS = (("roll-only", False), ("with yaw", True), ("chosen", "auto"))


def _mean(values) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="load_models.py", description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=20, help="realisations per case, seeds 0.. (default 20)")
    p.add_argument("--scenarios", default="A,B,C", help="comma list of cases (default A,B,C)")
    p.add_argument("--quick", action="store_true", help="one realisation of 60 s of case B (what the test runs)")
    p.add_argument("--workers", type=int, default=None, help="local Dask workers (default: one per core)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.realisations < 1:
        p.error("--realisations must be >= 1")
    scenarios = ["B"] if args.quick else [s.strip().upper() for s in args.scenarios.split(",") if s.strip()]
    n = 1 if args.quick else args.realisations
    base = replace(ExperimentConfig(), duration=60.0) if args.quick else ExperimentConfig()
    t0 = time.perf_counter()
    out: dict = {}
    with Engine("none" if args.workers == 1 else "local", args.workers) as engine:
        for sc in scenarios:
            out[sc] = {}
            for label, yaw in VARIANTS:
                study = run_study((sc,), ("open", "rhc"), (base.rhc_horizon,), n, 0, base=replace(base, yaw_load=yaw),
                                  engine=engine)
                runs = [r for r in study["runs"] if r["controller"] == "rhc"]
                out[sc][label] = {
                    "roll_rms_reduction_pct": _mean(r["roll_rms_reduction_pct"] for r in runs),
                    "mii_reduction_pct": _mean(r["mii_reduction_pct"] for r in runs),
                    "with_yaw": sum(r["load_model"] == "roll+yaw" for r in runs), "runs": len(runs),
                    "fallbacks": sum(r["fallbacks"] for r in runs),
                    "bound_violations": sum(r["bound_violations"] for r in runs),
                    "per_realisation_pct": [r["roll_rms_reduction_pct"] for r in runs]}
    print(f"RHC N = {base.rhc_horizon}, {n} realisation(s) per case of {base.duration:g} s; roll RMS reduction "
          f"(MII reduction); {time.perf_counter() - t0:.0f} s wall")
    fmt = lambda v: "n/a" if v is None else f"{v:.1f}"  # noqa: E731
    for sc, rows in out.items():
        cells = [f"{label} {fmt(r['roll_rms_reduction_pct'])} % ({fmt(r['mii_reduction_pct'])} %)"
                 for label, r in rows.items()]
        print(f"case {sc}: " + "; ".join(cells) + f"; the choice took the yaw moment in {rows['chosen']['with_yaw']}"
              f" of {rows['chosen']['runs']}")
    for label, _ in VARIANTS:
        vals = [rows[label]["roll_rms_reduction_pct"] for rows in out.values()]
        print(f"mean over the cases, {label}: {np.mean(vals):.1f} %")
    print(f"fallbacks {sum(r['fallbacks'] for rows in out.values() for r in rows.values())}, bound violations "
          f"{sum(r['bound_violations'] for rows in out.values() for r in rows.values())}")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "load_models.json")
    with open(path, "w") as fh:
        json.dump({"realisations": n, "cases": out}, fh, indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
