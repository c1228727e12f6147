"""step() time of the two disturbance models at N = 10, as a ratio in one run (forecasting issue: <= 1.3).

Both controllers of realisation 0 of case A replay the same open-loop measurement record (1200 steps) in
alternation, ``--repeat`` times; the fastest median of each is reported, and their ratio load / slides.

Usage: python benchmarks/model_step_timing.py [--repeat 3] [--horizon 10] [--quick]
"""

import argparse
import json
import os
import time

import numpy as np

from rhc.studies.experiment import ExperimentConfig, Realisation


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="model_step_timing.py", description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="alternating repetitions (default 3)")
    ap.add_argument("--horizon", type=int, default=10, help="RHC horizon N (default 10)")
    ap.add_argument("--quick", action="store_true", help="one repetition over 60 s (what the test runs)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results"),
                    help="folder for the JSON (default benchmarks/results)")
    args = ap.parse_args(argv)
    if args.repeat < 1 or args.horizon < 1:
        ap.error("--repeat and --horizon must be >= 1")
    cfg = ExperimentConfig(duration=60.0) if args.quick else ExperimentConfig()
    repeat = 1 if args.quick else args.repeat
    real = Realisation(cfg, 0)
    record = real.evaluate("open").y
    medians: dict[str, list[float]] = {"slides": [], "load": []}
    for _ in range(repeat):
        for d in medians:
            ctrl = real.controller("rhc", horizon=args.horizon, disturbance=d)
            times = []
            for y in record:
                t0 = time.perf_counter()
                ctrl.step(y)
                times.append(time.perf_counter() - t0)
            medians[d].append(float(np.median(times)))
    best = {d: min(v) for d, v in medians.items()}
    ratio = best["load"] / best["slides"]
    print(f"step() median at N = {args.horizon} over {len(record)} steps, fastest of {repeat}: "
          f"slides {1e6 * best['slides']:.1f} us, load {1e6 * best['load']:.1f} us; "
          f"ratio load / slides {ratio:.3f} (goal <= 1.3: {'met' if ratio <= 1.3 else 'MISSED'})")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "model_step_timing.json")
    with open(path, "w") as fh:
        json.dump({"horizon": args.horizon, "medians_s": medians, "ratio": ratio}, fh, indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
