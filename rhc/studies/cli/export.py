"""``rrs export``: the RHC that ``rrs run`` builds, exported as an FMI 2.0 co-simulation FMU (``rhc.export``).

The controller is the one realisation ``--seed`` of ``rrs run`` builds with the same options (hull, sea,
horizon, disturbance model, heading limit): identified on that realisation's open-loop record, or on the ship's
own log with ``--record`` (``rhc.studies.record``), and handed over where the open loop ends, whose estimate and
last command become the FMU's hand-over parameters. It prints what it exported: hull, sea, horizon, solver,
bounds and sizes. Needs a C compiler and fmpy (FMI 2.0's headers; ``pip install ".[fmu]"``).

Sources: the slides [DeDona2004].
"""

from __future__ import annotations

import os

from plant.scenarios import SCENARIOS
from plant.units import DEG, KNOT
from rhc.controller import HEADING_MARGIN
from rhc.qp import MAX_HORIZON
from rhc.studies.cli.options import (
    _base_config,
    _choices_list,
    _Formatter,
    _heading_limit,
    _int_at_least,
    _non_negative,
    _sailed,
    _sailing,
    _vessel,
    _window,
    add_command_delay,
    add_disturbance,
    add_sea,
)
from rhc.studies.experiment import IDENTIFICATION_MIN


def cmd_export(args, argv) -> int:
    """``rrs export``: build the controller of realisation ``--seed`` and write its FMU (module docstring)."""
    from rhc.export.fmu import check_fmu_tools, export_fmu
    from rhc.studies.experiment import Realisation
    from rhc.studies.record import controller_from_record, read_record

    if os.path.isdir(args.fmu):
        raise ValueError(f"--fmu {args.fmu!r} is a folder; give the FMU's file name")
    if args.record is not None and args.speed is None:
        raise ValueError("--record needs --speed: the speed in kn the log was logged at (the hull's model, "
                         "settings and load filters follow it; the scenario's speed is not the log's)")
    try:
        check_fmu_tools()  # before the identification's work, not after it
    except RuntimeError as exc:
        raise ValueError(str(exc)) from None
    base = _base_config(args)
    sc = _sailing(args, vessel=base.vessel)
    sailed = _sailed(args, base, sc)
    if args.record is None:
        ctrl = Realisation(sailed, args.seed).controller("rhc")
        origin = f"realisation seed {args.seed}"
    else:
        record = read_record(args.record, sailed.Ts, IDENTIFICATION_MIN)
        ctrl = controller_from_record(sailed, record)
        origin = f"the log {args.record}, {len(record.command)} rows = {len(record.command) * sailed.Ts:g} s"
    desc = export_fmu(ctrl, args.fmu, args.c_dir)
    limit = (f", {sailed.heading_constraint} heading limit {sailed.heading_limit / DEG:g} deg"
             if sailed.heading_limit else "")
    print(f"Exported the RHC of hull {sailed.vessel.name} at {sailed.scenario.speed / KNOT:.3g} kn, identified on "
          f"{origin} ({sailed.disturbance} disturbance model): horizon N = {desc.N}, solver {desc.solver} "
          f"(iteration budget {desc.iteration_budget}){limit}; rudder bounds {desc.u_max / DEG:g} deg and "
          f"{desc.du_max / desc.Ts / DEG:g} deg/s, period {desc.Ts:g} s, command delay {desc.command_delay} "
          f"periods; {desc.n} filter states, {desc.nvar} QP "
          f"variables, {desc.A_con.shape[0]} constraint rows")
    print(f"FMU {os.path.abspath(args.fmu)}" + (f"; C sources in {os.path.abspath(args.c_dir)}" if args.c_dir
                                                else ""))
    return 0


def add_parser(sub, own: dict) -> None:
    """Add this subcommand's parser to ``sub`` (``own``: the usage line's name, for a wrapping script)."""
    scenario_names = tuple(SCENARIOS)
    ex = sub.add_parser("export", help="the RHC of rrs run as an FMI 2.0 co-simulation FMU",
                        formatter_class=_Formatter, **own)
    ex.add_argument("--fmu", required=True, help="the FMU file to write")
    ex.add_argument("--c-dir", default=None, help="keep the generated C sources and library in this folder")
    ex.add_argument("--scenario", type=lambda s: _choices_list(scenario_names, upper=True)(s)[0], default=None,
                    help="A, B, C, M (naval vessel) or S1, S2 (container ship); default the hull's first (A, S1)")
    ex.add_argument("--seed", type=_int_at_least(0), default=0,
                    help="the realisation whose open-loop record the controller is identified on")
    ex.add_argument("--record", default=None, metavar="CSV",
                    help="identify on the ship's own open-loop log instead: a CSV with columns p, r, phi, psi "
                         "(rad/s, rad) and u (the rudder command, rad), one row every 0.25 s, at least "
                         f"{IDENTIFICATION_MIN:g} s (rhc.studies.record); needs --speed, the speed it was logged at")
    ex.add_argument("--horizon", type=_int_at_least(1, MAX_HORIZON), default=None,
                    help="RHC horizon N (samples); default as rrs run")
    ex.add_argument("--heading-limit", type=_heading_limit, default=None,
                    help="bound on the predicted heading deviation in deg (as rrs run; the solver is then DAQP)")
    ex.add_argument("--heading-margin", type=_non_negative, default=HEADING_MARGIN,
                    help=f"with --heading-limit: its tightening in forecast standard deviations (default "
                         f"{HEADING_MARGIN:g})")
    ex.add_argument("--heading-constraint", choices=("soft", "hard"), default="soft",
                    help="soft: slack with an exact penalty; hard: infeasible steps fall back")
    ex.add_argument("--vessel", type=_vessel, default="naval",
                    help="the hull: naval, container, module:Class or path/to/file.py:Class (as rrs run)")
    ex.add_argument("--identification", type=_window(IDENTIFICATION_MIN), default=None,
                    help="open-loop identification in s (default as rrs run)")
    ex.add_argument("--no-check", action="store_true", help="skip the hull's loading checks (as rrs run)")
    add_command_delay(ex, "with 1 the exported RHC predicts across the period (for a libcosim loop)")
    add_sea(ex)
    add_disturbance(ex, False)
    ex.set_defaults(duration=300.0, rudder_limits=None, load_order="auto", wave_input=None, out=None, json=None)
