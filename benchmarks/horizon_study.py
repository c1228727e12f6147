"""Horizon study: scenarios A, B, C x N in 1, 2, 5, 10, 15, 20 x 20 realisations (slides page 44).

Prints the table (mean +- std of roll RMS and MII reductions, yaw and rudder RMS, time at the rate limit),
the N = 10 vs N = 1 difference beside the slides' figures, writes JSON (--json, default
benchmarks/results/horizon_study.json) and a PNG. Same options as ``rrs horizon-study``; run
``python benchmarks/horizon_study.py --help``.
"""

import os
import sys

from rhc.cli import main

if __name__ == "__main__":
    args = sys.argv[1:]
    os.makedirs("benchmarks/results", exist_ok=True)
    if "--json" not in args:
        args += ["--json", "benchmarks/results/horizon_study.json"]
    if "--out" not in args:
        args += ["--out", "benchmarks/results"]
    raise SystemExit(main(["horizon-study", *args]))
