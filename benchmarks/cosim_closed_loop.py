"""The exported controller FMU against the package's ship FMU in libcosim, beside ``rrs run`` (issue 35).

Per case (A and B) and realisation (``--realisations`` from ``--seed``): the controller ``rrs run --command-delay
1`` builds (an RHC that predicts across one period of latency, ``RHCController.command_delay``) is exported as an
FMU (``rhc.export.fmu``) and connected to the ship of the same realisation (``rhc.studies.cosim``: a pythonfmu
FMU, the OSP system structure file of ``system_structure``), and libcosim runs the loop over the evaluation
window. libcosim's fixed-step master passes outputs on after each step, so its loop has one period of latency.
Reported beside it, on the same realisation: ``rrs run``'s loop (measure, solve, apply at once), ``rrs run
--command-delay 1`` (the same latency and controller in the package's own loop) and the delay-free RHC one
period late (what the latency costs a controller that ignores it).

Figures: roll RMS reduction of each (against the open loop), libcosim minus ``rrs run --command-delay 1`` (what
the export and the co-simulation add; goal 0.5 point), libcosim minus ``rrs run`` (issue 35's goal of 0.5
point, which includes the latency's cost), fallbacks of each.

Usage: python benchmarks/cosim_closed_loop.py [--realisations 1] [--seed 0] [--quick] [--out DIR]
"""

import shutil
import tempfile
from dataclasses import replace
from pathlib import Path

from _report import realisation_parser, write_report

from plant import seakeeping as sk
from plant.scenarios import scenario
from rhc.export.fmu import export_fmu
from rhc.studies.cosim import build_ship_fmu, run_closed_loop, system_structure
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.latency import OnePeriodLate

GOAL_POINTS = 0.5


def run(case: str, seed: int, duration: float, ship_fmu: Path) -> dict:
    """One realisation: libcosim's loop and the three Python loops (module docstring) on the same waves."""
    config = ExperimentConfig(scenario=scenario(case), duration=duration)
    real = Realisation(config, seed)
    open_roll = sk.rms(real.evaluate("open").roll)
    now = real.run_controller(real.controller("rhc"), "rhc", {"controller": "rhc"})
    unaware = real.run_controller(OnePeriodLate(real.controller("rhc")), "unaware", {"controller": "rhc"})
    delayed = Realisation(replace(config, command_delay=1), seed)
    late = delayed.run_controller(delayed.controller("rhc"), "late", {"controller": "rhc"})
    with tempfile.TemporaryDirectory() as tmp:
        export_fmu(delayed.controller("rhc"), Path(tmp) / "rhc.fmu")
        shutil.copy(ship_fmu, Path(tmp) / "RrsShip.fmu")
        structure = Path(tmp) / "OspSystemStructure.xml"
        structure.write_text(system_structure("rhc.fmu", "RrsShip.fmu", case, seed, config.Ts))
        rec = run_closed_loop(structure, duration)
    red = {"rrs_run": sk.reduction(sk.rms(now.roll), open_roll),
           "rrs_run_delay_1": sk.reduction(sk.rms(late.roll), open_roll),
           "unaware_late": sk.reduction(sk.rms(unaware.roll), open_roll),
           "libcosim": sk.reduction(rec.roll_rms, open_roll)}
    return {"case": case, "seed": seed, "duration_s": duration, **{f"reduction_{k}_pct": v for k, v in red.items()},
            "libcosim_minus_late_points": red["libcosim"] - red["rrs_run_delay_1"],
            "libcosim_minus_rrs_run_points": red["libcosim"] - red["rrs_run"],
            "fallbacks_rrs_run": now.fallbacks, "fallbacks_rrs_run_delay_1": late.fallbacks,
            "fallbacks_unaware_late": unaware.fallbacks, "fallbacks_libcosim": rec.fallback_count}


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
                      f"{r['reduction_rrs_run_delay_1_pct']:.2f} % (rrs run --command-delay 1), "
                      f"{r['reduction_rrs_run_pct']:.2f} % (rrs run), {r['reduction_unaware_late_pct']:.2f} % (the "
                      f"delay-free RHC one period late); fallbacks {r['fallbacks_libcosim']} / "
                      f"{r['fallbacks_rrs_run_delay_1']} / {r['fallbacks_rrs_run']} / {r['fallbacks_unaware_late']}",
                      flush=True)
    worst_late = max(abs(r["libcosim_minus_late_points"]) for r in rows)
    worst_run = max(abs(r["libcosim_minus_rrs_run_points"]) for r in rows)
    summary = {"worst_libcosim_minus_late_points": worst_late, "worst_libcosim_minus_rrs_run_points": worst_run,
               "late_goal_met": worst_late <= GOAL_POINTS, "rrs_run_goal_met": worst_run <= GOAL_POINTS}
    print(f"libcosim against rrs run --command-delay 1: at most {worst_late:.2g} point (goal {GOAL_POINTS}); against "
          f"rrs run: at most {worst_run:.2f} points (the latency's cost included)")
    write_report(args.out, "cosim_closed_loop", args.quick, args.seed, rows, summary)


if __name__ == "__main__":
    main()
