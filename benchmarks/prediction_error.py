"""k-step forecast error of the disturbance models on open-loop data (forecasting issue).

For scenarios A, B, C and each realisation, the open-loop reference run (autopilot only, 300 s after the
200 s identification) is filtered by each model's augmented Kalman filter, and at every sample the model
forecasts the next k = 1..20 samples with the rudder commands actually applied (``estimation.forecast``):

- ``slides``: the slides' output-disturbance shaping filter;
- ``load``: the AR wave-load model through the hull (the default);
- ``none``: the load model's filter with the load states zeroed, i.e. the hull's free response (no forecast).

Printed: RMS error of the roll angle and rate over k, relative to the open-loop roll (rate) RMS, and for the
load model the error of its load forecast against the simulator's true roll moment (read here only for
scoring), relative to the load's SD. Writes JSON and a PNG to benchmarks/results/.

Usage: python benchmarks/prediction_error.py [--realisations 5] [--scenarios A,B,C] [--quick]
"""

import argparse
import json
import os

import numpy as np

from estimation.forecast import filtered_states, kstep_forecasts
from plant.scenarios import scenario
from rhc.studies.experiment import ExperimentConfig, Realisation

MODELS = ("slides", "load", "none")


def forecast_errors(real: Realisation, steps: int) -> dict:
    """RMS k-step errors (k = 1..steps) of roll, roll rate and load for each model on the open-loop run."""
    res = real.results.get("open") or real.evaluate("open")
    cfg = real.config
    sub = int(round(cfg.Ts / cfg.dt))
    n = res.t_ctrl.size
    truth = res.state[::sub][:n]
    phi, p = truth[:, 4], truth[:, 2]
    load = real.sim.loads.forces(res.t_ctrl)[1] / cfg.vessel.restoring
    out = {}
    for name in MODELS:
        ctrl = real.controller("rhc", disturbance="slides" if name == "slides" else "load")
        model = ctrl.model
        X = filtered_states(ctrl.kalman, res.y, res.command)
        dist = model.disturbance_slice if name == "none" else None
        F = kstep_forecasts(model.A, model.B, X, res.command, steps, dist)
        m = F.shape[0]
        Yhat = F @ model.C.T
        rows = {"roll": [], "roll_rate": [], "load": []}
        for j in range(steps):
            rows["roll"].append(float(np.sqrt(np.mean((phi[j + 1:j + 1 + m] - Yhat[:, j, 2]) ** 2)) / np.std(phi)))
            rows["roll_rate"].append(float(np.sqrt(np.mean((p[j + 1:j + 1 + m] - Yhat[:, j, 0]) ** 2)) / np.std(p)))
            if name == "load":
                d = F[:, j, model.index("d_0")]
                rows["load"].append(float(np.sqrt(np.mean((load[j + 1:j + 1 + m] - d) ** 2)) / np.std(load)))
        out[name] = rows
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="prediction_error.py", description=__doc__.split("\n")[0])
    ap.add_argument("--realisations", type=int, default=5, help="realisations per scenario (default 5)")
    ap.add_argument("--scenarios", default="A,B,C", help="comma list of A, B, C, M (default A,B,C)")
    ap.add_argument("--steps", type=int, default=20, help="longest forecast in samples of 0.25 s (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="seed of realisation 0 (default 0)")
    ap.add_argument("--quick", action="store_true", help="one realisation of A, 12 steps (what the test runs)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results"),
                    help="folder for the JSON and PNG (default benchmarks/results)")
    args = ap.parse_args(argv)
    if args.quick:
        args.realisations, args.scenarios, args.steps = 1, "A", 12
    if args.realisations < 1 or args.steps < 1:
        ap.error("--realisations and --steps must be >= 1")
    scenarios = [s.strip().upper() for s in args.scenarios.split(",") if s.strip()]
    for s in scenarios:
        scenario(s)
    os.makedirs(args.out, exist_ok=True)
    summary = {}
    for sc in scenarios:
        cfg = ExperimentConfig(scenario=scenario(sc))
        runs = [forecast_errors(Realisation(cfg, args.seed + i), args.steps) for i in range(args.realisations)]
        summary[sc] = {m: {q: np.mean([r[m][q] for r in runs], axis=0).tolist() for q in runs[0][m] if runs[0][m][q]}
                       for m in MODELS}
        print(f"\nCase {sc}: k-step RMS forecast error / open-loop RMS, mean of {args.realisations} realisation(s)")
        print("   k  t [s] | roll: slides   load   none | rate: slides   load   none | load vs true load / SD")
        for j in range(args.steps):
            s = summary[sc]
            print(f"{j + 1:4d} {0.25 * (j + 1):6.2f} |       {s['slides']['roll'][j]:6.3f} {s['load']['roll'][j]:6.3f} "
                  f"{s['none']['roll'][j]:6.3f} |       {s['slides']['roll_rate'][j]:6.3f} "
                  f"{s['load']['roll_rate'][j]:6.3f} {s['none']['roll_rate'][j]:6.3f} | {s['load']['load'][j]:6.3f}")
    path = os.path.join(args.out, "prediction_error.json")
    with open(path, "w") as fh:
        json.dump({"realisations": args.realisations, "seed": args.seed, "steps": args.steps, "summary": summary},
                  fh, indent=1)
    print(f"\nJSON in {path}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(scenarios), figsize=(4.5 * len(scenarios), 3.6), squeeze=False)
    k = 0.25 * np.arange(1, args.steps + 1)
    for ax, sc in zip(axes[0], scenarios, strict=True):
        for m, style in zip(MODELS, ("-", "-", ":"), strict=True):
            ax.plot(k, summary[sc][m]["roll"], style, marker="o", ms=3, label=f"roll, {m}")
        ax.plot(k, summary[sc]["load"]["load"], "--", label="load (load model) vs true")
        ax.set_title(f"case {sc}")
        ax.set_xlabel("forecast lead [s]")
        ax.set_ylabel("RMS error / open-loop RMS")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(args.out, "prediction_error.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    print(f"Figure in {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
