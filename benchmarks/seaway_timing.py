"""Seaway performance (seaway issue): build a 1000-component realisation and evaluate 300 s of sway force,
roll and yaw moments at 0.05 s steps. Goal < 50 ms. Prints the median of 20 repetitions and writes JSON.

Usage: python benchmarks/seaway_timing.py [--json PATH]
"""

import argparse
import json
import os
import time

import numpy as np

from plant import WaveLoads, WaveRealisation, load_force_rao, scenario


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--json", default="benchmarks/results/seaway_timing.json")
    args = p.parse_args()
    load_force_rao()  # the table is parsed once per process and cached
    sc = scenario("A")
    t = np.arange(0.0, 300.0 + 1e-9, 0.05)
    times = []
    for seed in range(20):
        t0 = time.perf_counter()
        loads = WaveLoads.from_realisation(WaveRealisation.sample(sc.sea, sc.speed, seed))
        f = loads.forces(t)
        times.append(time.perf_counter() - t0)
    assert f.shape == (3, t.size)
    t0 = time.perf_counter()
    load_force_rao.cache_clear()
    load_force_rao()
    load_s = time.perf_counter() - t0
    med = float(np.median(times) * 1e3)
    print(f"Realisation (1000 components) + 300 s of [Y, K, N] at 0.05 s ({t.size} times): median {med:.1f} ms, "
          f"max {max(times) * 1e3:.1f} ms over 20 seeds (goal < 50 ms); RAO table load {load_s * 1e3:.0f} ms once")
    os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump({"median_ms": med, "max_ms": max(times) * 1e3, "rao_load_ms": load_s * 1e3, "n_times": t.size}, fh)
    print(f"JSON in {os.path.abspath(args.json)}")


if __name__ == "__main__":
    main()
