"""The ``rrs`` command: rudder-roll stabilisation studies from the terminal.

``rrs`` alone runs scenario A with the open loop, the RHC (N = 10) and the three thesis comparators on
5 realisations, prints the results table and writes figures to ``./rrs-results/``. Subcommands:

- ``rrs run``: one scenario, chosen controllers, options for horizon, realisations, duration, seed;
- ``rrs horizon-study``: the RHC over horizons and scenarios (``benchmarks/horizon_study.py``);
- ``rrs compare``: RHC against the comparators, and the thesis grid (``benchmarks/comparators.py``).

Degrees, percent and MII per minute appear only here, in the tables and the JSON records.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import replace

from rhc.model import DISTURBANCE_MODELS
from rhc.studies import figures
from rhc.studies.experiment import CONTROLLERS, ExperimentConfig
from rhc.studies.runner import SLIDES_CASE_A, rhc_label, run_study, scenario_bound, summarise, thesis_grid_table

TABLE_COLUMNS = (
    ("controller", "controller  ", "{:<12}"),
    ("roll_rms_deg", "roll RMS [deg]", "{:>8.2f}"),
    ("roll_rms_open_deg", "open [deg]", "{:>8.2f}"),
    ("roll_rms_reduction_pct", "RMS red [%]", "{:>8.1f}"),
    ("mii_per_min", "MII/min", "{:>8.2f}"),
    ("mii_open_per_min", "MII open", "{:>8.2f}"),
    ("mii_reduction_pct", "MII red [%]", "{:>8.1f}"),
    ("mii_rice_per_min", "MII Rice", "{:>8.2f}"),
    ("yaw_rms_deg", "yaw RMS [deg]", "{:>8.2f}"),
    ("rudder_rms_deg", "rudder RMS [deg]", "{:>8.2f}"),
    ("max_abs_rudder_deg", "max rudder [deg]", "{:>8.2f}"),
    ("max_abs_rudder_rate_deg_s", "max rate [deg/s]", "{:>8.2f}"),
    ("fraction_at_rate_limit", "at rate lim", "{:>8.2f}"),
    ("bound_violations", "violations", "{:>8d}"),
    ("fallbacks", "fallbacks", "{:>8d}"),
    ("faults", "faults", "{:>6d}"),
)
BOUND_COLUMNS = (("bound_roll_rms_reduction_pct", "bound [%]", "{:>8.1f}"),
                 ("fraction_of_bound", "% of bound", "{:>8.1%}"))


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2
        sys.stderr.write(f"rrs: error: {message}\n")
        raise SystemExit(2)


def _fmt(fmt: str, value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a".rjust(len(fmt.format(0)))
    if "d" in fmt:
        value = int(value)
    return fmt.format(value)


def format_table(summary: dict, names) -> str:
    """The results table (means over realisations), one row per controller (with the bound if computed)."""
    columns = TABLE_COLUMNS
    if any(summary[n].get("bound_roll_rms_reduction_pct") is not None for n in names):
        columns = columns[:4] + BOUND_COLUMNS + columns[4:]
    header = " | ".join(h for _, h, _ in columns)
    lines = [header, "-" * len(header)]
    for name in names:
        row = dict(summary[name], controller=name)
        cells = []
        for key, head, fmt in columns:
            text = row[key] if key == "controller" else _fmt(fmt, row.get(key))
            cells.append(str(text).ljust(len(head)) if key == "controller" else str(text).rjust(len(head)))
        lines.append(" | ".join(cells))
    return "\n".join(lines)


def _progress(done: int, total: int) -> None:
    width = 30
    filled = int(width * done / total)
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} realisations")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _csv_list(text: str, allowed=None, cast=str) -> list:
    items = [cast(x.strip()) for x in text.split(",") if x.strip()]
    if not items:
        raise ValueError("empty list")
    if allowed is not None:
        bad = [x for x in items if x not in allowed]
        if bad:
            raise ValueError(f"unknown {bad}; choose from {', '.join(allowed)}")
    return items


def _base_config(args) -> ExperimentConfig:
    cfg = ExperimentConfig()
    if getattr(args, "duration", None) is not None:
        cfg = replace(cfg, duration=float(args.duration))
    if getattr(args, "identification", None) is not None:
        cfg = replace(cfg, identification_time=float(args.identification))
    if getattr(args, "wave_input", None):
        cfg = replace(cfg, wave_input=args.wave_input)
    disturbances = _disturbances(args)
    return replace(cfg, disturbance=disturbances[0])


def _disturbances(args) -> list[str]:
    items = _csv_list(args.disturbance, DISTURBANCE_MODELS)
    if len(items) > 1 and args.command != "horizon-study":
        raise ValueError("--disturbance takes one model here (a list only for horizon-study)")
    return items


def cmd_run(args) -> int:
    controllers = _csv_list(args.controllers, CONTROLLERS)
    if "open" not in controllers:
        controllers = ["open", *controllers]
    if args.horizon < 1:
        raise ValueError(f"--horizon must be >= 1, got {args.horizon}")
    if not (0 < args.duration <= 1800) or abs(args.duration / 0.25 - round(args.duration / 0.25)) > 1e-9:
        raise ValueError(f"--duration must be a multiple of 0.25 s in (0, 1800], got {args.duration}")
    base = _base_config(args)
    t0 = time.perf_counter()
    study = run_study((args.scenario,), controllers, (args.horizon,), args.realisations, args.seed,
                      args.workers, base, args.rudder_area, keep_results=True, progress=_progress, bound=args.bound)
    wall = time.perf_counter() - t0
    summary = summarise(study["runs"], ("controller",))
    names = [n for n in controllers if n in summary]
    print(f"Scenario {args.scenario}: {args.realisations} realisation(s) of {args.duration:g} s after "
          f"{base.identification_time:g} s of open-loop identification; RHC horizon N = {args.horizon}, "
          f"{base.disturbance} disturbance model; "
          f"rudder {args.rudder_area or base.rudder.area:g} m^2; {wall:.1f} s wall")
    print(format_table(summary, names))
    bound = scenario_bound(args.scenario, base, args.rudder_area)
    print(f"Cheap-control limit (thesis eq. 5.8, unlimited rudder): roll RMS reduction <= {bound:.1f} %")
    if args.scenario.upper() == "A":
        lo, hi = SLIDES_CASE_A["roll_rms_reduction_pct"]
        mlo, mhi = SLIDES_CASE_A["mii_reduction_pct"]
        print(f"Slides, case A on their vessel: {lo:g}-{hi:g} % roll RMS and {mlo:g}-{mhi:g} % MII reduction")
    os.makedirs(args.out, exist_ok=True)
    results = study["results"].get((args.scenario.upper(), 0), {})
    for name in names:
        if name == "open" or "open" not in results:
            continue
        label = rhc_label(base.disturbance, args.horizon) if name == "rhc" else name
        if label in results:
            figures.time_series(results["open"], results[label], os.path.join(args.out, f"timeseries_{name}.png"),
                                f"Scenario {args.scenario}, realisation 0: open loop vs {name}")
    figures.reductions_bar({n: summary[n] for n in names if n != "open"}, os.path.join(args.out, "reductions.png"),
                           f"Scenario {args.scenario}: mean reductions over {args.realisations} realisation(s)")
    print(f"Figures in {os.path.abspath(args.out)}")
    if args.json:
        payload = {"scenario": args.scenario.upper(), "disturbance": base.disturbance, "runs": study["runs"],
                   "summary": summary}
        with open(args.json, "w") as fh:
            json.dump(payload, fh, indent=1)
        print(f"JSON in {os.path.abspath(args.json)}")
    return 0


def _pm(entry: dict, field: str, fmt: str = "{:6.1f}") -> str:
    m, sd = entry.get(field), entry.get(field + "_std")
    if m is None:
        return "   n/a        "
    return (fmt.format(m) + " +- " + (fmt.format(sd) if sd is not None else "   n/a")).rjust(14)


def _write_json(path, payload) -> None:
    if path:
        with open(path, "w") as fh:
            json.dump(payload, fh, indent=1)
        print(f"JSON in {os.path.abspath(path)}")


def cmd_horizon_study(args) -> int:
    scenarios = [x.upper() for x in _csv_list(args.scenarios, ("A", "B", "C", "M", "a", "b", "c", "m"))]
    horizons = _csv_list(args.horizons, cast=int)
    if min(horizons) < 1:
        raise ValueError("--horizons must all be >= 1")
    base = _base_config(args)
    disturbances = _disturbances(args)
    t0 = time.perf_counter()
    study = run_study(scenarios, ("open", "rhc"), horizons, args.realisations, args.seed, args.workers, base,
                      args.rudder_area, progress=_progress, disturbances=disturbances, bound=args.bound)
    wall = time.perf_counter() - t0
    summary = study["summary"]
    area = args.rudder_area or base.rudder.area
    print(f"Horizon study: {len(study['runs'])} runs ({args.realisations} realisations x {len(scenarios)} scenarios "
          f"x (open + {len(horizons)} horizons)), rudder {area:g} m^2, {wall:.1f} s wall on "
          f"{args.workers or os.cpu_count()} worker(s)")
    extra = {}
    for sc in scenarios:
        op = summary[f"{sc} open None None"]
        bound = scenario_bound(sc, base, args.rudder_area)
        print(f"\nCase {sc}: open-loop roll RMS {op['roll_rms_deg']:.2f} +- {op['roll_rms_deg_std'] or 0:.2f} deg, "
              f"MII {op['mii_per_min']:.2f}/min; cheap-control limit {bound:.1f} %")
        if args.bound:
            print(f"Clairvoyant bound (exact loads, both rudder bounds): {_pm(op, 'bound_roll_rms_reduction_pct')} %")
        print(" model      N | roll RMS red [%] |    MII red [%]  | yaw RMS [deg] | rudder RMS [deg] | at rate lim | "
              "viol | fallbacks")
        for d in disturbances:
            for N in horizons:
                e = summary[f"{sc} rhc {d} {N}"]
                of_bound = f" | {100 * e['fraction_of_bound']:5.1f} % of bound" if args.bound else ""
                print(f"{d:<7} {N:>4} | {_pm(e, 'roll_rms_reduction_pct')}   | {_pm(e, 'mii_reduction_pct')}  | "
                      f"{_pm(e, 'yaw_rms_deg', '{:5.2f}')}| {_pm(e, 'rudder_rms_deg', '{:5.2f}')}   | "
                      f"{e['fraction_at_rate_limit']:10.2f}  | {e['bound_violations']:4d} | {e['fallbacks']:9d}"
                      f"{of_bound}")
            if 1 in horizons and 10 in horizons:
                r1 = summary[f"{sc} rhc {d} 1"]["roll_rms_reduction_pct"]
                r10 = summary[f"{sc} rhc {d} 10"]["roll_rms_reduction_pct"]
                # A relative gain is only meaningful over a positive N = 1 reduction.
                rel = 100 * (r10 - r1) / r1 if r1 > 0 else None
                extra[f"{sc} {d}"] = {"n1_pct": r1, "n10_pct": r10, "n10_minus_n1_points": r10 - r1,
                                      "n10_over_n1_relative_pct": rel}
                rel_text = f"{rel:+.1f} % relative" if rel is not None else "N = 1 does not reduce roll"
                print(f"  {d} model, N = 10 vs N = 1: {r1:.1f} % -> {r10:.1f} %, {r10 - r1:+.1f} points "
                      f"({rel_text}); slides: about +10 %")
    if "A" in scenarios:
        lo, hi = SLIDES_CASE_A["roll_rms_reduction_pct"]
        mlo, mhi = SLIDES_CASE_A["mii_reduction_pct"]
        print(f"\nSlides (their vessel, case A, N = 10): {lo:g}-{hi:g} % roll RMS, {mlo:g}-{mhi:g} % MII reduction")
    os.makedirs(args.out, exist_ok=True)
    png = os.path.join(args.out, "horizon_study.png")
    figures.horizon_curves(summary, scenarios, horizons, png, disturbances)
    print(f"Figure in {os.path.abspath(png)}")
    _write_json(args.json, {"scenarios": scenarios, "horizons": horizons, "disturbances": disturbances,
                            "rudder_area": area,
                            "wall_s": wall, "runs": study["runs"], "summary": summary, "n10_vs_n1": extra})
    return 0


def cmd_compare(args) -> int:
    scenarios = [x.upper() for x in _csv_list(args.scenarios, ("A", "B", "C", "M", "a", "b", "c", "m"))]
    base = _base_config(args)
    t0 = time.perf_counter()
    study = run_study(scenarios, CONTROLLERS, (args.horizon,), args.realisations, args.seed, args.workers, base,
                      args.rudder_area, progress=_progress)
    wall = time.perf_counter() - t0
    area = args.rudder_area or base.rudder.area
    print(f"Comparators (redesigned on our hull) vs RHC N = {args.horizon}, {args.realisations} realisations, "
          f"rudder {area:g} m^2, {wall:.1f} s wall")
    per = {}
    os.makedirs(args.out, exist_ok=True)
    for sc in scenarios:
        runs = [r for r in study["runs"] if r["scenario"] == sc]
        summary = summarise(runs, ("controller",))
        per[sc] = summary
        print(f"\nCase {sc}:")
        print(format_table(summary, [n for n in CONTROLLERS if n in summary]))
        figures.reductions_bar({n: summary[n] for n in CONTROLLERS if n in summary and n != "open"},
                               os.path.join(args.out, f"compare_{sc}.png"), f"Case {sc}")
    grid = thesis_grid_table()
    print("\nThesis grid on the eq. 2.13 linear plant, roll RMS reduction [%] ours | thesis "
          "(lambda = 0.25; in brackets the narrow-band limit 1 - |S(j we)|)")
    print("  T [s] heading     we    |      cheap         |       notch        |    double notch")
    for row in grid:
        cells = []
        for name in ("cheap", "notch", "double-notch"):
            c = row[name]
            cells.append(f"{c['rms_pct']:5.0f} |{c['thesis_rms_pct']:3.0f} ({c['narrowband_rms_pct']:4.0f})")
        print(f"  {row['period_s']:5.0f} {row['heading']:<10} {row['omega_e']:5.3f} | " + " | ".join(
            f"{x:<18}" for x in cells))
    print(f"Figures in {os.path.abspath(args.out)}")
    _write_json(args.json, {"scenarios": scenarios, "rudder_area": area, "wall_s": wall, "runs": study["runs"],
                            "summary": per, "thesis_grid": grid})
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rrs", description="Rudder roll stabilisation by receding-horizon control (RHC).")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)

    def common(q, realisations):
        q.add_argument("--realisations", type=int, default=realisations, help="realisations per scenario")
        q.add_argument("--seed", type=int, default=0, help="seed of realisation 0 (i uses seed + i)")
        q.add_argument("--duration", type=float, default=300.0, help="evaluation length in s (<= 1800)")
        q.add_argument("--identification", type=float, default=None, help="open-loop identification length in s")
        q.add_argument("--rudder-area", type=float, default=None, help="rudder area in m^2 (default 2)")
        q.add_argument("--wave-input", choices=("force", "motion"), default=None)
        q.add_argument("--workers", type=int, default=None, help="processes (default: all cores; 1 = serial)")
        q.add_argument("--disturbance", default="load",
                       help="RHC disturbance model: load (wave loads through the hull, default) or slides "
                            "(the slides' output shaping filter); horizon-study takes a list, e.g. slides,load")
        q.add_argument("--json", default=None, help="write the records as JSON here")
        q.add_argument("--out", default="rrs-results", help="directory for the figures")

    def bound_option(q):
        q.add_argument("--bound", action="store_true",
                       help="also compute each realisation's clairvoyant bound (rhc.studies.limits; 10-30 s each)")

    run = sub.add_parser("run", help="one scenario, chosen controllers")
    bound_option(run)
    run.add_argument("--scenario", default="A", choices=("A", "B", "C", "M", "a", "b", "c", "m"))
    run.add_argument("--controllers", default=",".join(CONTROLLERS))
    run.add_argument("--horizon", type=int, default=10)
    common(run, 5)
    hs = sub.add_parser("horizon-study", help="RHC roll reduction versus horizon N")
    hs.add_argument("--scenarios", default="A,B,C")
    hs.add_argument("--horizons", default="1,2,5,10,15,20")
    common(hs, 20)
    bound_option(hs)
    cp = sub.add_parser("compare", help="RHC against the thesis comparators, and the thesis grid")
    cp.add_argument("--scenarios", default="A,B,C")
    cp.add_argument("--horizon", type=int, default=10)
    common(cp, 20)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv or ["run"])
    try:
        if args.command == "run":
            args.scenario = args.scenario.upper()
            return cmd_run(args)
        if args.command == "horizon-study":
            return cmd_horizon_study(args)
        return cmd_compare(args)
    except ValueError as exc:
        sys.stderr.write(f"rrs: error: {exc}\n")
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
