"""Wall time of the main job (rrs-polish issue): ``rrs`` with its defaults, end to end in a fresh process, beside
its import phase (``import rhc.studies.cli``, the same interpreter, the same run); goal: <= 8 s on this machine.

Each repetition runs the import alone, then ``rrs`` (case A, open loop, RHC and three comparators, five
realisations on the default local Dask cluster, six figures) into a scratch folder. The machine is shared,
so the median and the spread of the repetitions are printed, and the import time of the same repetition
(a peer that no study change can speed up) shows how loaded the machine was.

Usage: python benchmarks/rrs_wall.py [--repetitions 5] [--quick] [--out DIR]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
GOAL_S = 8.0
RRS = "import sys; from rhc.studies.cli import main; raise SystemExit(main(sys.argv[1:]))"


def timed(cmd, cwd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="rrs_wall.py", description=__doc__.split("\n")[0])
    p.add_argument("--repetitions", type=int, default=5, help="runs of rrs (default 5)")
    p.add_argument("--quick", action="store_true",
                   help="one short run (2 realisations of 30 s after 60 s; what the test runs)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.repetitions < 1:
        p.error("--repetitions must be >= 1")
    extra = ["--realisations", "2", "--duration", "30", "--identification", "60"] if args.quick else []
    n = 1 if args.quick else args.repetitions
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(n):
            imports = timed([sys.executable, "-c", "import rhc.studies.cli"], scratch)
            wall = timed([sys.executable, "-c", RRS, "--out", os.path.join(scratch, "figures"), *extra], scratch)
            rows.append({"rrs_s": wall, "imports_s": imports})
    walls = np.array([r["rrs_s"] for r in rows])
    med = float(np.median(walls))
    what = "rrs " + " ".join(extra) if extra else "rrs (defaults: case A, 5 realisations, 5 controllers, 6 figures)"
    print(f"{what}: median {med:.2f} s wall over {n} run(s) (min {walls.min():.2f}, max {walls.max():.2f}); "
          f"import phase alone {np.median([r['imports_s'] for r in rows]):.2f} s")
    if not args.quick:
        print(f"goal <= {GOAL_S:g} s: {'met' if med <= GOAL_S else 'MISSED'} (median); "
              f"{int(np.sum(walls <= GOAL_S))} of {n} runs within it")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "rrs_wall.json")
    with open(path, "w") as fh:
        json.dump({"command": what, "rows": rows, "median_s": med, "goal_s": GOAL_S, "quick": args.quick}, fh,
                  indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
