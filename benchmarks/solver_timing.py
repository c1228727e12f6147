"""Timing of the RHC step on the 0.25 s loop (RHC issue): for N in 1, 2, 5, 10, 20, 50.

For each horizon the controller runs a 300 s closed loop in scenario A (realisation 0, after the usual
200 s open-loop identification). Reported per step: the full ``RHCController.step()`` (filter update,
q = F x, bound update, warm-started OSQP solve, projection, filter prediction), the OSQP update+solve
alone, and a persistent DAQP model (``daqp.Model``, updated with the same q and bounds) solving the same
QPs for reference, with the largest difference between the two solutions. Median and p99 in microseconds.

Timings on a shared 2-core machine vary by up to 50 % between runs, so each horizon is run ``--repeat``
times (default 3) and the fastest run is reported; all runs are in the JSON.

Usage: python benchmarks/solver_timing.py [--json PATH] [--horizons 1,2,5,10,20,50] [--repeat 3]
"""

import argparse
import json
import os
import platform
import time

import numpy as np

from rhc.experiment import ExperimentConfig, Realisation


def closed_loop_step_times(real: Realisation, ctrl) -> list:
    """Run ``ctrl`` over the evaluation window of ``real`` and return the wall time of each ``step``."""
    times = []

    class Timed:
        fallback_count = 0
        last_used_fallback = False

        def step(self, y):
            t0 = time.perf_counter()
            u = ctrl.step(y)
            times.append(time.perf_counter() - t0)
            return u

        def reset(self):
            pass

    cfg = real.config
    real.sim.run(Timed(), cfg.duration, cfg.identification_time, real.x_id, real.d_id, None, cfg.Ts)
    return times


def time_horizon(N: int, real: Realisation, real_daqp: Realisation) -> dict:
    import daqp

    ctrl = real.controller("rhc", horizon=N)
    calls = []
    solve = ctrl.solve

    def recording_solve(x0, u_prev):
        plan = solve(x0, u_prev)
        calls.append((x0.copy(), u_prev, plan.copy(), ctrl.last_solve_time))
        return plan

    ctrl.solve = recording_solve
    step_times = closed_loop_step_times(real, ctrl)
    # DAQP on the same sequence of QPs: simple bounds |u| <= u_max, general rows E U in [l, u].
    E = np.eye(N) - np.eye(N, k=-1)
    model = daqp.Model()
    bu = np.concatenate([np.full(N, ctrl.u_max), np.full(N, ctrl.du_max)])
    bl = -bu
    model.setup(np.array(ctrl.H), np.zeros(N), E, bu.copy(), bl.copy(), np.zeros(2 * N, dtype=np.int32))
    daqp_times, diffs = [], []
    for x0, u_prev, plan, _ in calls:
        bu[N], bl[N] = u_prev + ctrl.du_max, u_prev - ctrl.du_max
        t0 = time.perf_counter()
        model.update(f=ctrl.F @ x0, bupper=bu, blower=bl)
        x, _, flag, _ = model.solve()
        daqp_times.append(time.perf_counter() - t0)
        if flag == 1:
            diffs.append(abs(float(x[0]) - float(plan[0])))
    us = lambda a: (float(np.median(a) * 1e6), float(np.percentile(a, 99) * 1e6))  # noqa: E731
    st, os_, dq = us(step_times), us([c[3] for c in calls]), us(daqp_times)
    sd = us(closed_loop_step_times(real_daqp, real_daqp.controller("rhc", horizon=N)))
    return {"N": N, "steps": len(step_times), "step_median_us": st[0], "step_p99_us": st[1],
            "osqp_median_us": os_[0], "osqp_p99_us": os_[1], "daqp_median_us": dq[0], "daqp_p99_us": dq[1],
            "step_daqp_backend_median_us": sd[0], "step_daqp_backend_p99_us": sd[1],
            "fallbacks": ctrl.fallback_count,
            "max_abs_u0_difference_rad": float(max(diffs)) if diffs else None}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", default="benchmarks/results/solver_timing.json")
    p.add_argument("--horizons", default="1,2,5,10,20,50")
    p.add_argument("--repeat", type=int, default=3, help="closed-loop runs per horizon; the fastest is reported")
    args = p.parse_args()
    horizons = [int(x) for x in args.horizons.split(",")]
    real = Realisation(ExperimentConfig(), 0)
    real_daqp = Realisation(ExperimentConfig(solver="daqp"), 0)
    rows = []
    for N in horizons:
        reps = [time_horizon(N, real, real_daqp) for _ in range(max(1, args.repeat))]
        best = min(reps, key=lambda r: r["step_median_us"])
        best["repetitions"] = [{k: r[k] for k in ("step_median_us", "step_p99_us", "osqp_median_us")} for r in reps]
        rows.append(best)
    print(f"RHC step timing, scenario A closed loop, 1200 steps per horizon, fastest of {args.repeat} runs "
          f"({platform.machine()}, {os.cpu_count()} cores)")
    print("   N | step median | step p99 | OSQP median | OSQP p99 | DAQP median | DAQP p99 | max |du0| OSQP-DAQP "
          "| step, DAQP backend: median, p99 | fallbacks")
    for r in rows:
        print(f"{r['N']:>4} | {r['step_median_us']:8.1f} us | {r['step_p99_us']:6.1f} us | "
              f"{r['osqp_median_us']:8.1f} us | {r['osqp_p99_us']:6.1f} us | {r['daqp_median_us']:8.1f} us | "
              f"{r['daqp_p99_us']:6.1f} us | "
              f"{r['max_abs_u0_difference_rad'] or 0:.1e} rad | {r['step_daqp_backend_median_us']:7.1f} us, "
              f"{r['step_daqp_backend_p99_us']:6.1f} us | {r['fallbacks']}")
    print("Goal: step() median <= 100 us and p99 <= 300 us at N = 10.")
    os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump({"machine": platform.platform(), "cpu_count": os.cpu_count(), "rows": rows}, fh, indent=1)
    print(f"JSON in {os.path.abspath(args.json)}")


if __name__ == "__main__":
    main()
