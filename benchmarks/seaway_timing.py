"""Seaway performance (seaway issue): build a 1000-component realisation and evaluate 300 s of sway force,
roll and yaw moments at 0.05 s steps; goal < 50 ms. Prints the median of 20 repetitions and writes JSON.

Usage: python benchmarks/seaway_timing.py [--repeat 20] [--quick] [--out DIR]
"""

import argparse
import json
import os
import time

import numpy as np

from plant import WaveLoads, WaveRealisation, load_force_rao, scenario

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
GOAL_MS = 50.0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="seaway_timing.py", description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=20, help="repetitions, one seed each (default 20)")
    p.add_argument("--quick", action="store_true", help="3 repetitions (what the test runs)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error("--repeat must be >= 1")
    repeat = 3 if args.quick else args.repeat
    load_force_rao()  # the table is parsed once per process and cached
    sc = scenario("A")
    t = np.arange(0.0, 300.0 + 1e-9, 0.05)
    times = []
    for seed in range(repeat):
        t0 = time.perf_counter()
        loads = WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, seed))
        f = loads.forces(t)
        times.append(time.perf_counter() - t0)
    if f.shape != (3, t.size):
        raise RuntimeError(f"loads of shape {f.shape}, expected {(3, t.size)}")
    t0 = time.perf_counter()
    load_force_rao.cache_clear()
    load_force_rao()
    load_s = time.perf_counter() - t0
    med = float(np.median(times) * 1e3)
    verdict = "met" if med < GOAL_MS else f"MISSED by {med - GOAL_MS:.1f} ms"
    print(f"Realisation (1000 components) + 300 s of [Y, K, N] at 0.05 s ({t.size} times): median {med:.1f} ms, "
          f"max {max(times) * 1e3:.1f} ms over {repeat} seeds (goal < {GOAL_MS:g} ms: {verdict}); RAO table load "
          f"{load_s * 1e3:.0f} ms once")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "seaway_timing.json")
    with open(path, "w") as fh:
        json.dump({"median_ms": med, "max_ms": max(times) * 1e3, "rao_load_ms": load_s * 1e3, "n_times": t.size,
                   "goal_met": med < GOAL_MS}, fh)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
