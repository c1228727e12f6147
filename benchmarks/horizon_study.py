"""Horizon study: scenarios A, B, C x N in 1, 2, 5, 10, 15, 20 x 20 realisations (slides page 44).

Prints the table (mean +- std of roll RMS and MII reductions, yaw and rudder RMS, time at the rate limit),
the N = 10 vs N = 1 difference beside the slides' figures, writes JSON (--json, default
benchmarks/results/horizon_study.json) and a PNG. Same options as ``rrs horizon-study``; run
``python benchmarks/horizon_study.py --help``; ``--quick`` is one short realisation of A (what the test runs).
"""

from _wrapper import run

if __name__ == "__main__":
    raise SystemExit(run("horizon-study", "horizon_study",
                         ["--scenarios", "A", "--horizons", "1,10", "--realisations", "1", "--duration", "30",
                          "--identification", "60", "--workers", "1", "--disturbance", "slides,load"]))
