"""What a wave preview costs in time: the controller's step, and a whole closed loop with each sensor.

On case A realisations (N = 40, with DAQP, what ``solver="auto"`` picks there, and with OSQP, the design's
solver; BLAS on one thread, as in a study), every controller sails the same closed loop with preview none,
exact, surrogate (rho 0.93) and radar. Each step of ``RHCController.step`` is
timed (CPU time, ``time.process_time``; wall beside it) without the sensor, whose cost is counted in the closed
loop instead: the wall time of the whole 300 s run, sensor and simulation included. Goals (wave-preview
issue): the step with preview at most 1.5x the step without at the same N, and a closed loop with the radar
at most 3x the one without. Ratios are taken within one run on this shared machine; medians over the steps,
and over the realisations for the loops. Writes JSON to benchmarks/results/preview_timing.json.

Usage: python benchmarks/preview_timing.py [--realisations 3] [--seed 0] [--horizon 40] [--quick]
"""

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np
from threadpoolctl import threadpool_limits

from plant.scenarios import scenario
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.preview_feed import PreviewFeed

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
SENSORS = ("none", "exact", "surrogate", "radar")
SOLVERS = ("daqp", "osqp")


class TimedStep:
    """Wraps the RHC so that each of its steps is timed (CPU and wall), whatever feeds it."""

    def __init__(self, ctrl) -> None:
        self.ctrl, self.cpu, self.wall = ctrl, [], []

    @property
    def telemetry(self):
        return self.ctrl.telemetry

    @property
    def model(self):
        return self.ctrl.model

    def step(self, y, u_prev=None, psi_ref=None, preview=None):
        c0, w0 = time.process_time(), time.perf_counter()
        u = self.ctrl.step(y, u_prev, psi_ref, preview)
        self.cpu.append(time.process_time() - c0)
        self.wall.append(time.perf_counter() - w0)
        return u


def one_realisation(seed: int, horizon: int, duration: float, identification: float | None) -> dict:
    base = ExperimentConfig(scenario=scenario("A"), horizon=horizon, duration=duration,
                            identification_time=identification)
    real = Realisation(base, seed)
    out = {}
    for solver, sensor in ((s, k) for s in SOLVERS for k in SENSORS):
        real.config = replace(base, preview=sensor, solver=solver)
        ctrl = real.controller("rhc")
        if isinstance(ctrl, PreviewFeed):
            timed = TimedStep(ctrl.controller)
            ctrl.controller = timed
        else:
            timed = ctrl = TimedStep(ctrl)
        t0 = time.perf_counter()
        label = f"{solver} {sensor}"
        real.run_controller(ctrl, label, {"controller": "rhc"})
        loop = time.perf_counter() - t0
        out[label] = {"step_cpu_median_us": 1e6 * float(np.median(timed.cpu)),
                       "step_cpu_p99_us": 1e6 * float(np.percentile(timed.cpu, 99)),
                       "step_wall_median_us": 1e6 * float(np.median(timed.wall)),
                       "loop_wall_s": loop,
                       "roll_rms_reduction_pct": real.measures(label).roll_rms_reduction_pct,
                       "fallbacks": real.measures(label).fallbacks}
    real.config = base
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--realisations", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--horizon", type=int, default=40)
    p.add_argument("--duration", type=float, default=300.0)
    p.add_argument("--identification", type=float, default=None)
    p.add_argument("--out", default=RESULTS)
    p.add_argument("--json", default=None, help="JSON output (default: preview_timing.json in --out)")
    p.add_argument("--quick", action="store_true", help="one realisation of 60 s after 100 s of identification")
    a = p.parse_args(argv)
    if a.quick:
        a.realisations, a.duration, a.identification = 1, 60.0, 100.0
    a.json = a.json or os.path.join(a.out, "preview_timing.json")
    with threadpool_limits(1):
        rows = [one_realisation(a.seed + i, a.horizon, a.duration, a.identification) for i in range(a.realisations)]
    summary, goals = {}, {}
    for label in rows[0]:
        summary[label] = {k: float(np.median([r[label][k] for r in rows])) for k in rows[0][label]}
    print(f"Preview timing: case A, N = {a.horizon}, {a.realisations} realisation(s) of {a.duration:g} s (medians)")
    print(f"{'solver, preview':<16} | step CPU [us] (p99) | step wall [us] | x no preview | loop wall [s] | "
          "x no preview | roll red [%] | fallbacks")
    for solver in SOLVERS:
        ref = summary[f"{solver} none"]
        for sensor in SENSORS:
            s = summary[f"{solver} {sensor}"]
            s["step_cpu_ratio"] = s["step_cpu_median_us"] / ref["step_cpu_median_us"]
            s["loop_ratio"] = s["loop_wall_s"] / ref["loop_wall_s"]
            print(f"{solver + ', ' + sensor:<16} | {s['step_cpu_median_us']:8.0f} ({s['step_cpu_p99_us']:6.0f}) | "
                  f"{s['step_wall_median_us']:14.0f} | {s['step_cpu_ratio']:12.2f} | {s['loop_wall_s']:13.2f} | "
                  f"{s['loop_ratio']:12.2f} | {s['roll_rms_reduction_pct']:12.1f} | {s['fallbacks']:9.0f}")
        goals[solver] = {"step_ratio_max": max(summary[f"{solver} {k}"]["step_cpu_ratio"] for k in SENSORS[1:]),
                         "step_overhead_max_us": max(summary[f"{solver} {k}"]["step_cpu_median_us"]
                                                     - ref["step_cpu_median_us"] for k in SENSORS[1:]),
                         "radar_loop_ratio": summary[f"{solver} radar"]["loop_ratio"]}
        g = goals[solver]
        print(f"{solver}: step with preview <= 1.5x without? worst {g['step_ratio_max']:.2f}x "
              f"(+{g['step_overhead_max_us']:.0f} us); radar closed loop <= 3x without? {g['radar_loop_ratio']:.2f}x")
    os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
    with open(a.json, "w") as fh:
        json.dump({"config": vars(a), "rows": rows, "summary": summary, "goals": goals}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
