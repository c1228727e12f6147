"""How the default RHC weights were chosen: a grid in beam seas (scenario A), as the slides tuned (page 44).

Each weight set runs the RHC (N = 10) on 4 realisations of case A (seeds 200-203, not those of the studies)
and reports the mean roll RMS and MII reductions and the yaw RMS. The defaults of ``RHCWeights`` are a
point of the plateau with low yaw interference; they are then kept fixed for every scenario.

Usage: python benchmarks/tune_weights.py [--realisations 4] [--disturbance load|slides] [--quick] [--out DIR]
"""

import argparse
import itertools
import json
import os

import numpy as np

from plant.units import to_deg
from rhc.cost import RHCWeights
from rhc.studies.engine import Engine, TaskFailure
from rhc.studies.experiment import ExperimentConfig, Realisation

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def score(args):
    w, realisations, disturbance, duration = args
    cfg = ExperimentConfig(weights=RHCWeights(**w), disturbance=disturbance, duration=duration)
    red, mii, yaw = [], [], []
    for seed in range(200, 200 + realisations):
        real = Realisation(cfg, seed)
        real.evaluate("open")
        real.evaluate("rhc")
        m = real.measures("rhc")
        red.append(m.roll_rms_reduction_pct)
        mii.append(m.mii_reduction_pct)
        yaw.append(float(to_deg(m.yaw_rms)))
    return {"weights": w, "roll_rms_reduction_pct": float(np.mean(red)), "mii_reduction_pct": float(np.nanmean(mii)),
            "yaw_rms_deg": float(np.mean(yaw))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="tune_weights.py", description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=4, help="realisations per weight set (default 4)")
    p.add_argument("--disturbance", choices=("load", "slides"), default="load", help="RHC disturbance model")
    p.add_argument("--quick", action="store_true", help="two weight sets, one 30 s realisation (the test)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.realisations < 1:
        p.error("--realisations must be >= 1")
    grid = [dict(Qp=a, Qphi=b, Sp=c, R=d, Qpsi=0.02)
            for a, b, c, d in itertools.product([0.0, 0.3], [1.0, 10.0, 30.0], [0.0, 20.0], [0.001, 0.01, 0.1])]
    realisations, duration = args.realisations, 300.0
    if args.quick:
        grid, realisations, duration = grid[:2], 1, 30.0
    with Engine("none" if args.quick else "local") as engine:
        rows = engine.map(score, [(w, realisations, args.disturbance, duration) for w in grid])
    failed = [r for r in rows if isinstance(r, TaskFailure)]
    if failed:
        raise SystemExit(f"{len(failed)} weight set(s) failed, first: {failed[0].error}")
    rows.sort(key=lambda r: -r["roll_rms_reduction_pct"])
    print(f"RHC weights in case A, N = 10, {args.disturbance} model, {realisations} realisations each (best first)")
    print("   Qp   Qphi    Sp      R | roll RMS red [%] | MII red [%] | yaw RMS [deg]")
    for r in rows:
        w = r["weights"]
        print(f"{w['Qp']:5.1f} {w['Qphi']:6.1f} {w['Sp']:5.1f} {w['R']:6.3f} | {r['roll_rms_reduction_pct']:16.1f} | "
              f"{r['mii_reduction_pct']:11.1f} | {r['yaw_rms_deg']:8.2f}")
    d = RHCWeights()
    print(f"Defaults: Qp={d.Qp}, Qphi={d.Qphi}, Sp={d.Sp}, R={d.R}, Qpsi={d.Qpsi}")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "tune_weights.json")
    with open(path, "w") as fh:
        json.dump([{k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in r.items()}
                   for r in rows], fh, indent=1, allow_nan=False)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
