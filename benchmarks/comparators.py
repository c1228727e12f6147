"""RHC vs the thesis comparators (cheap, single notch, double notch, redesigned on our hull) vs open loop
on cases A, B, C, and the thesis grid on the eq. 2.13 linear plant beside tables 5.1-6.6.

Writes JSON (--json, default benchmarks/results/comparators.json) and PNG bar charts. Same options as
``rrs compare``; run ``python benchmarks/comparators.py --help``.
"""

import os
import sys

from rhc.cli import main

if __name__ == "__main__":
    args = sys.argv[1:]
    os.makedirs("benchmarks/results", exist_ok=True)
    if "--json" not in args:
        args += ["--json", "benchmarks/results/comparators.json"]
    if "--out" not in args:
        args += ["--out", "benchmarks/results"]
    raise SystemExit(main(["compare", *args]))
