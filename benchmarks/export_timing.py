"""CPU time of the exported C step against the Python step, in the same run (``rhc.export``; issue 35).

Configurations: case A without a heading limit (the default: OSQP, N = 10) and case B with the 5 deg limit (the
heading-limited default: DAQP, N = 30). Per realisation the shipped controller, handed over from the open loop,
sails the evaluation window with every ``step`` timed in the thread's CPU time (``time.thread_time``, which
leaves out what the shared machine gives other processes); the same controller exported to C and handed the same
state then steps on the same measurements, timed the same way. The C figure is that of the ctypes call
(``CController.step``), so it includes the binding's conversions: an upper bound on the C step itself.

Goals (issue 35): the C step's median <= 0.8x the Python step's and its p99 <= 300 us, in both configurations.

Usage: python benchmarks/export_timing.py [--realisations 3] [--seed 0] [--quick] [--out DIR]
"""

import tempfile
import time

import numpy as np
from _report import realisation_parser, write_report

from plant.scenarios import scenario
from plant.units import DEG
from rhc.export import CController, build_shared, export_c
from rhc.studies.experiment import ExperimentConfig, Realisation

CONFIGS = (("A", None), ("B", 5.0))
MEDIAN_RATIO_GOAL = 0.8
P99_GOAL_US = 300.0


class Timed:
    """A controller with every ``step``'s thread CPU time and measurement kept."""

    def __init__(self, ctrl) -> None:
        self.ctrl, self.cpu, self.y = ctrl, [], []

    def step(self, y, u_prev=None):
        self.y.append(None if y is None else np.array(y, dtype=float))
        c0 = time.thread_time()
        u = self.ctrl.step(y, u_prev)
        self.cpu.append(time.thread_time() - c0)
        return u

    def reset(self, x0=None) -> None:
        self.ctrl.reset(x0)

    @property
    def telemetry(self):
        return self.ctrl.telemetry


def run(case: str, limit: float | None, seed: int, duration: float) -> dict:
    """Python and C step times over one realisation of one configuration (microseconds)."""
    config = ExperimentConfig(scenario=scenario(case), duration=duration,
                              heading_limit=None if limit is None else limit * DEG)
    real = Realisation(config, seed)
    handed = real.controller("rhc")
    timed = Timed(real.controller("rhc"))
    real.run_controller(timed, "rhc", {"controller": "rhc"})
    with tempfile.TemporaryDirectory() as tmp:
        desc = export_c(handed, tmp)
        c = CController(build_shared(tmp), desc)
        c.hand_over(handed)
        cpu_c = []
        for y in timed.y:
            c0 = time.thread_time()
            c.step(y)
            cpu_c.append(time.thread_time() - c0)
    py, cc = 1e6 * np.array(timed.cpu), 1e6 * np.array(cpu_c)
    return {"case": case, "limit_deg": limit, "seed": seed, "solver": desc.solver, "N": desc.N, "steps": py.size,
            "py_median_us": float(np.median(py)), "py_p99_us": float(np.percentile(py, 99)),
            "c_median_us": float(np.median(cc)), "c_p99_us": float(np.percentile(cc, 99)),
            "median_ratio": float(np.median(cc) / np.median(py))}


def main() -> None:
    args = realisation_parser("export_timing.py", __doc__, 3, "case A, one realisation of 60 s").parse_args()
    configs = CONFIGS[:1] if args.quick else CONFIGS
    realisations, duration = (1, 60.0) if args.quick else (args.realisations, 300.0)
    rows = []
    for case, limit in configs:
        for seed in range(args.seed, args.seed + realisations):
            row = run(case, limit, seed, duration)
            rows.append(row)
            print(f"{case} {'free' if limit is None else f'{limit:g} deg'} {row['solver']} N={row['N']} seed {seed}: "
                  f"Python median {row['py_median_us']:.0f} us, p99 {row['py_p99_us']:.0f} us; C median "
                  f"{row['c_median_us']:.0f} us, p99 {row['c_p99_us']:.0f} us; median ratio "
                  f"{row['median_ratio']:.2f}", flush=True)
    worst_ratio = max(r["median_ratio"] for r in rows)
    worst_p99 = max(r["c_p99_us"] for r in rows)
    summary = {"worst_median_ratio": worst_ratio, "worst_c_p99_us": worst_p99,
               "goal_met": worst_ratio <= MEDIAN_RATIO_GOAL and worst_p99 <= P99_GOAL_US}
    print(f"worst median ratio C / Python {worst_ratio:.2f} (goal {MEDIAN_RATIO_GOAL}), worst C p99 "
          f"{worst_p99:.0f} us (goal {P99_GOAL_US:g}): goal {'met' if summary['goal_met'] else 'missed'}")
    write_report(args.out, "export_timing", args.quick, args.seed, rows, summary)


if __name__ == "__main__":
    main()
