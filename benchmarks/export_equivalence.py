"""The exported C controller in the closed loop against the Python one (``rhc.export``; issue 35).

Per configuration (case A and B, without and with the 5 deg heading limit, the default solver and horizon of
each: OSQP at N = 10 without the limit, DAQP at N = 30 with it) and realisation (``--realisations`` from
``--seed``): the shipped controller is built and handed over from the open loop as ``rrs`` does; the same
controller is exported to C, compiled and handed the same state (``CController.hand_over``); both sail the same
waves with the same sensor noise. Reported: roll RMS reduction of each, their relative roll RMS difference,
fallbacks of each (per 1200 steps) and the largest difference of their commands (the loops part once one side
falls back alone, so this is not the replay figure of ``tests/test_export.py``).

Goals (issue 35): roll RMS within a relative 1e-3 of the Python controller's and fallback counts within 5 per
1200 steps, in every configuration and realisation.

Usage: python benchmarks/export_equivalence.py [--realisations 5] [--seed 0] [--quick] [--out DIR]
"""

import tempfile

import numpy as np
from _report import realisation_parser, write_report

from plant import seakeeping as sk
from plant.scenarios import scenario
from plant.units import DEG
from rhc.export import CController, build_shared, export_c
from rhc.studies.experiment import ExperimentConfig, Realisation

CONFIGS = (("A", None), ("A", 5.0), ("B", None), ("B", 5.0))
ROLL_GOAL = 1e-3
FALLBACK_GOAL = 5  # per 1200 steps


def run(case: str, limit: float | None, seed: int, duration: float) -> dict:
    """One realisation of one configuration: the Python and the C controller on the same waves."""
    config = ExperimentConfig(scenario=scenario(case), duration=duration,
                              heading_limit=None if limit is None else limit * DEG)
    real = Realisation(config, seed)
    open_roll = sk.rms(real.evaluate("open").roll)
    py = real.controller("rhc")
    res_py = real.run_controller(py, "rhc", {"controller": "rhc"})
    handed = real.controller("rhc")
    with tempfile.TemporaryDirectory() as tmp:
        desc = export_c(handed, tmp)
        c = CController(build_shared(tmp), desc)
        c.hand_over(handed)
        res_c = real.run_controller(c, "rhc-c", {"controller": "rhc"})
    steps = res_py.command.size
    roll_py, roll_c = sk.rms(res_py.roll), sk.rms(res_c.roll)
    return {"case": case, "limit_deg": limit, "seed": seed, "solver": desc.solver, "N": desc.N, "steps": steps,
            "reduction_py_pct": sk.reduction(roll_py, open_roll), "reduction_c_pct": sk.reduction(roll_c, open_roll),
            "roll_rel_diff": abs(roll_c - roll_py) / roll_py, "fallbacks_py": res_py.fallbacks,
            "fallbacks_c": res_c.fallbacks,
            "fallback_diff_per_1200": abs(res_c.fallbacks - res_py.fallbacks) * 1200 / steps,
            "max_command_diff_deg": float(np.max(np.abs(res_c.command - res_py.command))) / DEG}


def main() -> None:
    args = realisation_parser("export_equivalence.py", __doc__, 5,
                              "case A without the limit, one realisation of 60 s").parse_args()
    configs = CONFIGS[:1] if args.quick else CONFIGS
    realisations, duration = (1, 60.0) if args.quick else (args.realisations, 300.0)
    rows = []
    for case, limit in configs:
        for seed in range(args.seed, args.seed + realisations):
            row = run(case, limit, seed, duration)
            rows.append(row)
            print(f"{case} {'free' if limit is None else f'{limit:g} deg'} {row['solver']} N={row['N']} "
                  f"seed {seed}: roll RMS reduction {row['reduction_py_pct']:.2f} % (Python) "
                  f"{row['reduction_c_pct']:.2f} % (C), relative difference {row['roll_rel_diff']:.1e}; "
                  f"fallbacks {row['fallbacks_py']} / {row['fallbacks_c']}; largest command difference "
                  f"{row['max_command_diff_deg']:.2e} deg", flush=True)
    worst_roll = max(r["roll_rel_diff"] for r in rows)
    worst_fallbacks = max(r["fallback_diff_per_1200"] for r in rows)
    summary = {"worst_roll_rel_diff": worst_roll, "worst_fallback_diff_per_1200": worst_fallbacks,
               "goal_met": worst_roll <= ROLL_GOAL and worst_fallbacks <= FALLBACK_GOAL}
    verdict = "met" if summary["goal_met"] else "missed"
    print(f"worst relative roll RMS difference {worst_roll:.1e} (goal {ROLL_GOAL:g}), worst fallback difference "
          f"{worst_fallbacks:.1f} per 1200 steps (goal {FALLBACK_GOAL}): goal {verdict}")
    write_report(args.out, "export_equivalence", args.quick, args.seed, rows, summary)


if __name__ == "__main__":
    main()
