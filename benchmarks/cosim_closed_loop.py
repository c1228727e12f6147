"""The exported controller FMU against the package's ship FMU in libcosim, beside ``rrs run`` (issue 35).

Per case (A and B) and realisation (``--realisations`` from ``--seed``): the controller ``rrs run`` builds is
exported as an FMU (``rhc.export.fmu``) and connected to the ship of the same realisation (``rhc.studies.cosim``:
a pythonfmu FMU, the OSP system structure file of ``system_structure``), and libcosim runs the loop over the
evaluation window. Reported beside it, on the same realisation: ``rrs run``'s loop (measure, solve, apply at
once) and the same Python controller one period late (``OnePeriodLate``: libcosim's fixed-step master passes
outputs on after each step, so its loop has one period of latency).

Figures: roll RMS reduction of each (against the open loop), libcosim minus the late Python loop (what the
export and the co-simulation add; goal 0.5 point), libcosim minus ``rrs run`` (issue 35's goal of 0.5 point,
which includes the latency's cost), fallbacks of each.

Usage: python benchmarks/cosim_closed_loop.py [--realisations 1] [--seed 0] [--quick] [--out DIR]
"""

import shutil
import tempfile
from pathlib import Path

from _report import realisation_parser, write_report

from plant import seakeeping as sk
from plant.scenarios import scenario
from rhc.export.fmu import export_fmu
from rhc.studies.cosim import OnePeriodLate, build_ship_fmu, run_closed_loop, system_structure
from rhc.studies.experiment import ExperimentConfig, Realisation

GOAL_POINTS = 0.5


def run(case: str, seed: int, duration: float, ship_fmu: Path) -> dict:
    """One realisation: libcosim's loop, the late Python loop and ``rrs run``'s loop on the same waves."""
    real = Realisation(ExperimentConfig(scenario=scenario(case), duration=duration), seed)
    open_roll = sk.rms(real.evaluate("open").roll)
    now = real.run_controller(real.controller("rhc"), "rhc", {"controller": "rhc"})
    late_ctrl = OnePeriodLate(real.controller("rhc"))
    late = real.run_controller(late_ctrl, "late", {"controller": "rhc"})
    with tempfile.TemporaryDirectory() as tmp:
        export_fmu(real.controller("rhc"), Path(tmp) / "rhc.fmu")
        shutil.copy(ship_fmu, Path(tmp) / "RrsShip.fmu")
        structure = Path(tmp) / "OspSystemStructure.xml"
        structure.write_text(system_structure("rhc.fmu", "RrsShip.fmu", case, seed, real.config.Ts))
        rec = run_closed_loop(structure, duration)
    red = {"rrs_run": sk.reduction(sk.rms(now.roll), open_roll),
           "python_late": sk.reduction(sk.rms(late.roll), open_roll),
           "libcosim": sk.reduction(rec.roll_rms, open_roll)}
    return {"case": case, "seed": seed, "duration_s": duration, **{f"reduction_{k}_pct": v for k, v in red.items()},
            "libcosim_minus_late_points": red["libcosim"] - red["python_late"],
            "libcosim_minus_rrs_run_points": red["libcosim"] - red["rrs_run"],
            "fallbacks_rrs_run": now.fallbacks, "fallbacks_python_late": late.fallbacks,
            "fallbacks_libcosim": rec.fallback_count}


def main() -> None:
    args = realisation_parser("cosim_closed_loop.py", __doc__, 1, "case A, one realisation of 60 s").parse_args()
    cases, realisations, duration = (("A",), 1, 60.0) if args.quick else (("A", "B"), args.realisations, 300.0)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ship = build_ship_fmu(tmp)
        for case in cases:
            for seed in range(args.seed, args.seed + realisations):
                r = run(case, seed, duration, ship)
                rows.append(r)
                print(f"case {case} seed {seed}: roll RMS reduction {r['reduction_libcosim_pct']:.2f} % (libcosim), "
                      f"{r['reduction_python_late_pct']:.2f} % (Python, one period late), "
                      f"{r['reduction_rrs_run_pct']:.2f} % (rrs run); fallbacks {r['fallbacks_libcosim']} / "
                      f"{r['fallbacks_python_late']} / {r['fallbacks_rrs_run']}", flush=True)
    worst_late = max(abs(r["libcosim_minus_late_points"]) for r in rows)
    worst_run = max(abs(r["libcosim_minus_rrs_run_points"]) for r in rows)
    summary = {"worst_libcosim_minus_late_points": worst_late, "worst_libcosim_minus_rrs_run_points": worst_run,
               "late_goal_met": worst_late <= GOAL_POINTS, "rrs_run_goal_met": worst_run <= GOAL_POINTS}
    print(f"libcosim against the late Python loop: at most {worst_late:.2g} point (goal {GOAL_POINTS}); against "
          f"rrs run: at most {worst_run:.2f} points (the latency's cost included)")
    write_report(args.out, "cosim_closed_loop", args.quick, args.seed, rows, summary)


if __name__ == "__main__":
    main()
