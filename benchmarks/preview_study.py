"""Wave preview against horizon: roll reduction for N x sensor x scenario, beside the clairvoyant bound.

For each scenario (default A, B, C) and realisation, the shipped RHC (load model, its own Kalman filter; DAQP,
so that no step is cut by a solver budget) runs at each horizon N (default 10, 20, 40, 60) with each preview
sensor (default none, surrogate rho = 0.98 / 0.93 / 0.85 / 0.70, radar at its defaults, exact). Every row of
a realisation sails the same waves from the same hand-over with the same sensor noise; the clairvoyant bound
(``rhc.studies.limits``) is that realisation's. Prints the mean roll RMS and MII reductions per sensor and N,
the gain of the longest horizon over the shortest, and the bound; writes JSON and a PNG (reduction against N,
one line per sensor) to benchmarks/results/. Realisations run on the Dask engine (``--scheduler``,
``--workers``; ``rhc.studies.engine``).

Usage: python benchmarks/preview_study.py [--scenarios A,B,C] [--horizons 10,20,40,60] [--sensors ...]
       [--realisations 20] [--seed 0] [--duration 300] [--quick]
"""

import argparse
import json
import os
from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from plant.scenarios import scenario  # noqa: E402
from rhc.studies.engine import Engine, TaskFailure, check_scheduler  # noqa: E402
from rhc.studies.experiment import ExperimentConfig, Realisation  # noqa: E402
from rhc.studies.limits import clairvoyant_bound  # noqa: E402

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
SENSORS = ("none", "surrogate:0.98", "surrogate:0.93", "surrogate:0.85", "surrogate:0.7", "radar", "exact")


# "<sensor>+faults": the sensor fails in turn over these fractions of the window (lost, late, NaN, absurd,
# ragged), 75 % of it in all.
FAULTS = (("lost", 0.15, 0.3), ("late", 0.3, 0.45), ("nonfinite", 0.45, 0.6), ("absurd", 0.6, 0.75),
          ("shape", 0.75, 0.9))


def sensor_config(base: ExperimentConfig, sensor: str) -> ExperimentConfig:
    """``base`` with the preview ``sensor``: ``"surrogate:RHO"`` gives the correlation, a ``"+faults"`` suffix
    fails the sensor over ``FAULTS``."""
    name, plus, faults = sensor.partition("+")
    if plus and faults != "faults":
        raise ValueError(f"unknown sensor suffix {faults!r} in {sensor!r} (only +faults)")
    kind, _, rho = name.partition(":")
    cfg = replace(base, preview=kind)
    if rho:
        cfg = replace(cfg, preview_correlation=float(rho))
    if plus:
        d = base.duration
        cfg = replace(cfg, preview_faults=tuple((k, a * d, b * d) for k, a, b in FAULTS))
    return cfg


def realisation_task(args) -> dict:
    """``{"rows": {(sensor, N): (roll %, MII %, fallbacks, violations, corr)}, "bound": %}`` of one realisation."""
    sc, seed, horizons, sensors, duration, identification = args
    base = ExperimentConfig(scenario=scenario(sc), duration=duration, identification_time=identification,
                            solver="daqp")
    real = Realisation(base, seed)
    real.evaluate("open")
    rows = {}
    for sensor in sensors:
        # The realisation's identification, waves and noise are shared: only the preview differs.
        real.config = sensor_config(base, sensor)
        for N in horizons:
            label = f"{sensor} N={N}"
            real.evaluate("rhc", horizon=N, label=label)
            m = real.measures(label)
            rows[f"{sensor}|{N}"] = {"roll": m.roll_rms_reduction_pct, "mii": m.mii_reduction_pct,
                                     "fallbacks": m.fallbacks, "violations": m.bound_violations,
                                     "faults": m.faults,
                                     "correlation": m.preview_correlation}
            del real.results[label]
    real.config = base
    return {"scenario": sc, "seed": seed, "rows": rows, "bound": clairvoyant_bound(real).reduction_pct}


def summarise(outs: list[dict], scenarios, sensors, horizons) -> dict:
    """Mean and SD per scenario, sensor and N over the realisations."""
    table = {}
    for sc in scenarios:
        mine = [o for o in outs if o["scenario"] == sc]
        entry = {"bound": float(np.mean([o["bound"] for o in mine])), "realisations": len(mine), "rows": {}}
        for sensor in sensors:
            for N in horizons:
                vals = [o["rows"][f"{sensor}|{N}"] for o in mine]
                corr = [v["correlation"] for v in vals if v["correlation"]]
                entry["rows"][f"{sensor}|{N}"] = {
                    "roll_pct": float(np.mean([v["roll"] for v in vals])),
                    "roll_sd": float(np.std([v["roll"] for v in vals])),
                    "mii_pct": float(np.nanmean([v["mii"] for v in vals])),
                    "fallbacks": int(sum(v["fallbacks"] for v in vals)),
                    "faults": int(sum(v["faults"] for v in vals)),
                    "violations": int(sum(v["violations"] for v in vals)),
                    "correlation": ({k: float(np.mean([c[k] for c in corr if c[k] is not None]))
                                     for k in corr[0]} if corr else None)}
        table[sc] = entry
    return table


def print_table(table: dict, sensors, horizons) -> None:
    for sc, entry in table.items():
        print(f"\nCase {sc}: {entry['realisations']} realisation(s); clairvoyant bound {entry['bound']:.1f} % roll RMS "
              "reduction")
        print(f"{'sensor':<16} | " + " | ".join(f"N={N:<3} roll / MII [%]" for N in horizons)
              + f" | N={horizons[-1]} - N={horizons[0]} | corr 1/5/10 s | fallbacks | viol")
        for sensor in sensors:
            cells, fb, viol = [], 0, 0
            for N in horizons:
                e = entry["rows"][f"{sensor}|{N}"]
                cells.append(f"{e['roll_pct']:5.1f} +- {e['roll_sd']:3.1f} / {e['mii_pct']:5.1f}")
                fb += e["fallbacks"]
                viol += e["violations"]
            gain = entry["rows"][f"{sensor}|{horizons[-1]}"]["roll_pct"] - entry["rows"][f"{sensor}|{horizons[0]}"][
                "roll_pct"]
            c = entry["rows"][f"{sensor}|{horizons[-1]}"]["correlation"]
            corr = "-" if c is None else "/".join(f"{c.get(k, float('nan')):.2f}" for k in (1.0, 5.0, 10.0))
            print(f"{sensor:<16} | " + " | ".join(f"{x:<21}" for x in cells)
                  + f" | {gain:+13.1f} | {corr:>13} | {fb:9d} | {viol:4d}")


def figure(table: dict, sensors, horizons, path) -> None:
    fig, axes = plt.subplots(1, len(table), figsize=(4.6 * len(table), 4.2), squeeze=False)
    for ax, (sc, entry) in zip(axes[0], table.items(), strict=True):
        for i, sensor in enumerate(sensors):
            y = [entry["rows"][f"{sensor}|{N}"]["roll_pct"] for N in horizons]
            ax.plot(horizons, y, marker="o", color=f"C{i}", label=sensor.replace(":", " rho "))
        ax.axhline(entry["bound"], color="k", ls="--", lw=0.8, label="clairvoyant bound")
        ax.set_title(f"case {sc}")
        ax.set_xlabel("horizon N [samples of 0.25 s]")
        ax.set_ylabel("roll RMS reduction [%]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("RHC with wave preview: roll RMS reduction against horizon, one line per sensor")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenarios", default="A,B,C")
    p.add_argument("--horizons", default="10,20,40,60")
    p.add_argument("--sensors", default=",".join(SENSORS),
                   help="comma list of none, surrogate:RHO, radar, exact, each optionally with +faults")
    p.add_argument("--realisations", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration", type=float, default=300.0)
    p.add_argument("--identification", type=float, default=None)
    p.add_argument("--scheduler", type=check_scheduler, default="local")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--json", default=None, help="JSON output (default: preview_study.json in --out)")
    p.add_argument("--out", default=RESULTS)
    p.add_argument("--quick", action="store_true", help="case A, N 10 and 40, three sensors, one 60 s realisation")
    a = p.parse_args(argv)
    a.json = a.json or os.path.join(a.out, "preview_study.json")
    if a.quick:
        a.scenarios, a.horizons, a.sensors = "A", "10,40", "none,surrogate:0.85,exact"
        a.realisations, a.duration, a.identification, a.workers = 1, 60.0, 100.0, 1
    scenarios = [s.strip().upper() for s in a.scenarios.split(",")]
    horizons = [int(n) for n in a.horizons.split(",")]
    sensors = [s.strip() for s in a.sensors.split(",")]
    for s in sensors:
        sensor_config(ExperimentConfig(), s)  # an unknown sensor fails here, before any work
    tasks = [(sc, a.seed + i, horizons, sensors, a.duration, a.identification)
             for sc in scenarios for i in range(a.realisations)]
    scheduler = "none" if a.workers == 1 and a.scheduler == "local" else a.scheduler
    with Engine(scheduler, a.workers) as engine:
        outs = engine.map(realisation_task, tasks)
    failed = [o for o in outs if isinstance(o, TaskFailure)]
    for f in failed:
        print(f"a realisation failed: {f.error}")
    outs = [o for o in outs if not isinstance(o, TaskFailure)]
    table = summarise(outs, scenarios, sensors, horizons)
    print(f"Preview study: seeds {a.seed}..{a.seed + a.realisations - 1}, {a.duration:g} s each; mean +- SD of the "
          "roll RMS reduction, MII reduction")
    print_table(table, sensors, horizons)
    os.makedirs(a.out, exist_ok=True)
    png = os.path.join(a.out, "preview_study.png")
    figure(table, sensors, horizons, png)
    os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
    with open(a.json, "w") as fh:
        json.dump({"config": {"scenarios": scenarios, "horizons": horizons, "sensors": sensors,
                              "realisations": a.realisations, "seed": a.seed, "duration_s": a.duration,
                              "solver": "daqp"},
                   "summary": table, "runs": outs, "failures": len(failed)}, fh, indent=1)
    print(f"Figure in {png}; JSON in {a.json}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
