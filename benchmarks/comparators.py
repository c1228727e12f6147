"""RHC vs the thesis comparators (cheap, single notch, double notch, redesigned on our hull) vs open loop
on cases A, B, C, and the thesis grid on the eq. 2.13 linear plant beside tables 5.1-6.6.

Writes JSON (--json, default benchmarks/results/comparators.json) and PNG bar charts. Same options as
``rrs compare``; run ``python benchmarks/comparators.py --help``; ``--quick`` is one short realisation of A.
"""

from _wrapper import run

if __name__ == "__main__":
    raise SystemExit(run("compare", "comparators",
                         ["--scenarios", "A", "--realisations", "1", "--duration", "30", "--identification", "60",
                          "--workers", "1"]))
