"""Worst-case cost of one control step: latency and iterations of ``RHCController.step`` in closed loop.

Configurations: case A (beam) and case B (quartering) x without / with the 5 deg heading limit x OSQP /
DAQP x N = 10 / 30, each sailed over ``--realisations`` realisations of 300 s (84 give 100 800 steps per
configuration) from ``--seed`` (default 2000; the iteration budgets were chosen on seeds 0-19). Every
``step()`` is timed in wall-clock (``perf_counter``) and in the thread's CPU time (``thread_time``, which
leaves out the time the shared machine gives other processes), and its solver iterations and whether it
hit the step's budget (``RHCController.iteration_budget``, the default of each configuration) are kept.

Per configuration it prints p50 / p99 / p99.9 / max of step time and iterations, max / median, p99.9 as a share
of the 0.25 s period, the share of steps that hit the budget, and their cost in roll: each realisation in which
a step hit the budget is sailed again on the same waves with a 20000-iteration budget, and the roll RMS
reductions of both runs are compared (a run whose steps never hit the budget is the same run).

Goals (bounded-step issue): max step <= 20x its median in every configuration; in the default heading-limited
configuration (case B, 5 deg, N = 30, the default solver) p99.9 < 2 % of the period; budget hits cost at most
0.5 point of roll RMS reduction.

Usage: python benchmarks/step_latency.py [--realisations 84] [--seed 2000] [--workers 2] [--only CONFIGS] [--quick]
       [--out DIR]
"""

import argparse
import copy
import json
import os
import time
from dataclasses import replace

import numpy as np

from plant.scenarios import scenario
from plant.units import DEG
from rhc.studies.engine import Engine, TaskFailure
from rhc.studies.experiment import ExperimentConfig, Realisation

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
CASES = ("A", "B")
# (heading limit in deg or None, solver, horizon) for each case.
VARIANTS = tuple((limit, solver, N) for limit in (None, 5.0) for solver in ("osqp", "daqp") for N in (10, 30))
# The budget of the reference runs: 5x OSQP's default, 200x DAQP's (the cap OSQP had before budgets; with the
# heading limit it still stops about 2 % of OSQP's case-A steps, which never converge).
UNBOUNDED = 20000
PERIOD = 0.25
# What RHCController(solver="auto"), the default, runs with a heading limit.
DEFAULT_LIMITED_SOLVER = "daqp"


class TimedController:
    """``ctrl`` with every ``step`` timed (wall and thread CPU) and its iterations and budget hits logged."""

    def __init__(self, ctrl) -> None:
        self.ctrl = ctrl
        self.wall, self.cpu, self.iterations, self.budget_hits = [], [], [], 0

    def step(self, y, u_prev=None, psi_ref=None):
        before = self.ctrl.fault_counts["budget_exceeded"]
        c0, t0 = time.thread_time(), time.perf_counter()
        u = self.ctrl.step(y, u_prev, psi_ref)
        t1, c1 = time.perf_counter(), time.thread_time()
        self.wall.append(t1 - t0)
        self.cpu.append(c1 - c0)
        self.iterations.append(self.ctrl.last_iterations)
        self.budget_hits += self.ctrl.fault_counts["budget_exceeded"] - before
        return u

    def reset(self, x0=None) -> None:
        self.ctrl.reset(x0)

    @property
    def telemetry(self):
        return self.ctrl.telemetry


def label(case: str, limit, solver: str, N: int) -> str:
    return f"{case} {'5deg' if limit else 'free'} {solver} N={N}"


def task(args) -> list[dict]:
    case, seed, duration, variants = args
    base = ExperimentConfig(scenario=scenario(case), duration=duration)
    real = Realisation(base, seed)
    real.evaluate("open")
    rows = []
    for limit, solver, N in variants:
        view = copy.copy(real)  # this realisation's waves, identification and hand-over, another controller
        view.config = replace(base, heading_limit=None if limit is None else limit * DEG, solver=solver, horizon=N)
        name = label(case, limit, solver, N)
        timed = TimedController(view.controller("rhc"))
        real.run_controller(timed, name, {"controller": "rhc"})
        m = real.measures(name)
        row = {"config": name, "seed": seed, "wall": timed.wall, "cpu": timed.cpu, "iterations": timed.iterations,
               "budget": timed.ctrl.iteration_budget, "budget_hits": timed.budget_hits,
               "roll_reduction_pct": m.roll_rms_reduction_pct, "peak_heading_deg": m.max_abs_heading_deviation / DEG,
               "bound_violations": m.bound_violations, "fallbacks": m.fallbacks}
        row["roll_reduction_unbounded_pct"] = row["roll_reduction_pct"]
        if timed.budget_hits:
            view.config = replace(view.config, iteration_budget=UNBOUNDED)
            real.run_controller(view.controller("rhc"), name + " unbounded", {"controller": "rhc"})
            row["roll_reduction_unbounded_pct"] = real.measures(name + " unbounded").roll_rms_reduction_pct
        rows.append(row)
    return rows


def summarise(rows: list[dict]) -> dict:
    """Percentiles of step time (wall and CPU, s) and iterations over all steps of one configuration."""
    wall, cpu = np.concatenate([r["wall"] for r in rows]), np.concatenate([r["cpu"] for r in rows])
    its = np.concatenate([r["iterations"] for r in rows])
    pct = (50, 99, 99.9)
    out = {"steps": int(wall.size), "realisations": len(rows), "budget": rows[0]["budget"]}
    for key, x in (("wall_s", wall), ("cpu_s", cpu), ("iterations", its)):
        out[key] = {**{f"p{p:g}": float(np.percentile(x, p)) for p in pct}, "max": float(x.max())}
        out[key]["max_over_median"] = out[key]["max"] / max(out[key]["p50"], 1e-12)
    hits = sum(r["budget_hits"] for r in rows)
    red = np.array([r["roll_reduction_pct"] for r in rows])
    unb = np.array([r["roll_reduction_unbounded_pct"] for r in rows])
    out.update(budget_hits=hits, budget_hit_share=hits / wall.size, roll_reduction_pct=float(red.mean()),
               roll_reduction_unbounded_pct=float(unb.mean()), budget_roll_cost_points=float(unb.mean() - red.mean()),
               largest_budget_roll_cost_points=float(np.max(unb - red)),
               bound_violations=int(sum(r["bound_violations"] for r in rows)),
               fallbacks=int(sum(r["fallbacks"] for r in rows)),
               largest_peak_heading_deg=float(max(r["peak_heading_deg"] for r in rows)),
               p999_share_of_period_wall=float(np.percentile(wall, 99.9) / PERIOD),
               p999_share_of_period_cpu=float(np.percentile(cpu, 99.9) / PERIOD))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="step_latency.py", description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=84, help="realisations per case (default 84: 100800 steps)")
    p.add_argument("--seed", type=int, default=2000, help="first realisation's seed (default 2000)")
    p.add_argument("--workers", type=int, default=None, help="local Dask workers (default: one per core)")
    p.add_argument("--only", default=None,
                   help="comma list of configurations to run, e.g. 'A free osqp N=10,B 5deg daqp N=30' (default all)")
    p.add_argument("--quick", action="store_true", help="one realisation of 30 s per case (what the test runs)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.realisations < 1:
        p.error("--realisations must be >= 1")
    n, duration = (1, 30.0) if args.quick else (args.realisations, 300.0)
    wanted = None if args.only is None else {c.strip() for c in args.only.split(",") if c.strip()}
    known = {label(case, *v) for case in CASES for v in VARIANTS}
    if wanted is not None and not wanted <= known:
        p.error(f"--only: unknown configurations {sorted(wanted - known)}; known: {sorted(known)}")
    tasks = [(case, args.seed + i, duration, tuple(v for v in VARIANTS if wanted is None or label(case, *v) in wanted))
             for case in CASES for i in range(n)]
    tasks = [t for t in tasks if t[3]]
    t0 = time.perf_counter()
    with Engine("none" if args.workers == 1 else "local", args.workers) as engine:
        outs = engine.map(task, tasks)
    failures = [o.error for o in outs if isinstance(o, TaskFailure)]
    by = {}
    for rows in outs:
        if not isinstance(rows, TaskFailure):
            for r in rows:
                by.setdefault(r["config"], []).append(r)
    summary = {name: summarise(rows) for name, rows in by.items()}
    print(f"{n} realisation(s) of {duration:g} s per case from seed {args.seed}, {time.perf_counter() - t0:.0f} s "
          f"wall; step time in ms (wall-clock | thread CPU), iterations; budget = the configuration's default")
    head = (f"{'configuration':>20} | {'steps':>6} | {'wall p50 p99 p99.9 max':>27} {'max/p50':>7} | "
            f"{'cpu p50 p99 p99.9 max':>27} {'max/p50':>7} | {'iterations p50 p99.9 max':>24} {'budget':>6} | "
            f"{'hits':>7} | roll red [%] cost")
    print(head)
    for name, s in summary.items():
        w, c, it = s["wall_s"], s["cpu_s"], s["iterations"]
        quantiles = ("p50", "p99", "p99.9", "max")
        print(f"{name:>20} | {s['steps']:>6} | " + " ".join(f"{w[k] * 1e3:6.2f}" for k in quantiles)
              + f" {w['max_over_median']:7.1f} | " + " ".join(f"{c[k] * 1e3:6.2f}" for k in quantiles)
              + f" {c['max_over_median']:7.1f} | {it['p50']:6.0f} {it['p99.9']:8.0f} {it['max']:8.0f} "
              f"{s['budget']:>6} | {s['budget_hit_share']:7.1e} | {s['roll_reduction_pct']:5.1f} "
              f"{s['budget_roll_cost_points']:+.2f}")
    default = summary.get(label("B", 5.0, DEFAULT_LIMITED_SOLVER, 30))
    if default is not None:
        print(f"default heading-limited configuration (B, 5 deg, N = 30, {DEFAULT_LIMITED_SOLVER}): p99.9 step "
              f"{default['wall_s']['p99.9'] * 1e3:.2f} ms wall = {100 * default['p999_share_of_period_wall']:.2f} % "
              f"of the period, {default['cpu_s']['p99.9'] * 1e3:.2f} ms CPU = "
              f"{100 * default['p999_share_of_period_cpu']:.2f} % (goal < 2 %)")
    worst_ratio = max(s["wall_s"]["max_over_median"] for s in summary.values())
    worst_cpu = max(s["cpu_s"]["max_over_median"] for s in summary.values())
    cost = max(s["budget_roll_cost_points"] for s in summary.values())
    print(f"largest max/median over the configurations: wall {worst_ratio:.1f}, CPU {worst_cpu:.1f} (goal <= 20); "
          f"largest roll cost of budget hits {cost:+.2f} points (goal <= 0.5); bound violations "
          f"{sum(s['bound_violations'] for s in summary.values())}; failures {len(failures)}")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "step_latency.json")
    with open(path, "w") as fh:
        json.dump({"realisations": n, "duration_s": duration, "seed": args.seed, "summary": summary,
                   "failures": failures}, fh, indent=1)
    print(f"JSON in {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
