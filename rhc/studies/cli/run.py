"""``rrs run``: one scenario, chosen controllers, options for horizon, realisations, duration, seed.

The scenario's sea or any sea (``--hs``, ``--period``, ``--heading``, ``--speed`` override the scenario's
values); the results table, the figures of realisation 0 and the reductions, and the JSON of
``rhc.studies.cli``.

Sources: [Macovez2008], [DeDona2004].
"""

from __future__ import annotations

import os
import sys
import textwrap
import time
from dataclasses import replace

from plant.scenarios import SCENARIOS, scenario
from plant.units import DEG, KNOT
from rhc.controller import HEADING_MARGIN
from rhc.qp import MAX_HORIZON
from rhc.studies.cli.options import (
    CONTROLLER_HELP,
    SCENARIO_HELP,
    _base_config,
    _check_hull,
    _choices_list,
    _config_block,
    _describe,
    _describe_preview,
    _engine,
    _Formatter,
    _heading_limit,
    _int_at_least,
    _non_negative,
    _sailed,
    _sailing,
    _sea_block,
    _window,
    add_command_delay,
    add_common,
    add_disturbance,
    add_preview,
    add_sea,
    derived_line,
)
from rhc.studies.cli.output import (
    _bound_line,
    _exit_status,
    _fmt,
    _progress,
    _report_failures,
    _write_json,
    _write_timeseries,
    format_table,
    nest_summary,
)
from rhc.studies.experiment import AFTER_CHANGE_WINDOW, CONTROLLERS, comparator_design_error
from rhc.studies.preview_feed import CORRELATION_LEADS, radar_coverage
from rhc.studies.runner import SLIDES_CASE_A, rhc_label, run_study, scenario_bound, summarise


def _designable(controllers: list[str], config, argv: list[str]) -> list[str]:
    """``controllers`` without the comparators that cannot be designed on the hull at its speed: left out with a
    note when the list is the default, refused (naming each and why) when ``--controllers`` asked for them."""
    blocked = {n: why for n in controllers if n not in ("open", "rhc") and (why := comparator_design_error(n, config))}
    if not blocked:
        return controllers
    left = [n for n in controllers if n not in blocked]
    where = f"the {config.vessel.name} at {config.scenario.speed / KNOT:.3g} kn"
    by_reason: dict[str, list[str]] = {}
    for n, why in blocked.items():
        by_reason.setdefault(why, []).append(n)
    reasons = "; ".join(why if len(by_reason) == 1 else f"{', '.join(ns)}: {why}" for why, ns in by_reason.items())
    if any(a == "--controllers" or a.startswith("--controllers=") for a in argv):
        raise ValueError(f"{', '.join(blocked)} cannot be designed on {where} ({reasons}); sail without them: "
                         f"--controllers {','.join(left)}")
    sys.stderr.write(f"rrs: note: {', '.join(blocked)} left out: they cannot be designed on {where} ({reasons})\n")
    return left


def cmd_run(args, argv) -> int:
    from rhc.studies import figures

    controllers = list(args.controllers)
    if "open" not in controllers:
        controllers = ["open", *controllers]
    base = _base_config(args)
    sc = _sailing(args, vessel=base.vessel)
    name = sc if isinstance(sc, str) else sc.name
    speed = scenario(sc).speed if isinstance(sc, str) else sc.speed
    if base.change_to is not None:  # the new sea meets the ship at the run's speed (--speed), not the scenario's
        base = replace(base, scenario=scenario(sc) if isinstance(sc, str) else sc,
                       change_to=replace(base.change_to, speed=speed))
    _check_hull(args, base.vessel, base.rudder, [speed])
    sailed = _sailed(args, base, sc)
    controllers = _designable(controllers, sailed, argv)
    label = rhc_label(base.disturbance, args.horizon)
    cheap_limit: dict = {}

    def draw_first(_scenario: str, index: int, results: dict, model) -> None:
        # Realisation 0's figures (and the scenario's cheap-control limit) are done here while the workers
        # sail the other realisations.
        if index != 0:
            return
        try:
            cheap_limit["bound"] = scenario_bound(sc, base, args.rudder_area)
        except ValueError as exc:  # e.g. a hull whose rudder-to-roll response has no right-half-plane zero
            cheap_limit["error"] = exc
        if "open" not in results:
            return
        runs = {n: results[label if n == "rhc" else n] for n in controllers if (label if n == "rhc" else n) in results}
        for ctrl, res in runs.items():
            if ctrl != "open":
                figures.time_series(runs["open"], res, os.path.join(args.out, f"timeseries_{ctrl}.png"),
                                    f"Scenario {name}, realisation 0: open loop vs {ctrl}", ctrl,
                                    base.u_max, base.rate)
        figures.roll_spectra(runs, os.path.join(args.out, "roll_spectra.png"), model,
                             f"Scenario {name}, realisation 0: roll spectra")

    t0 = time.perf_counter()
    with _engine(args) as engine:
        study = run_study((sc,), controllers, (args.horizon,), args.realisations, args.seed,
                          args.workers, base, args.rudder_area, keep_results="all" if args.timeseries else "first",
                          progress=_progress(args.realisations), bound=args.bound, engine=engine,
                          on_realisation=draw_first)
    wall = time.perf_counter() - t0
    _report_failures(study["failures"])
    if not study["runs"]:
        return _exit_status(study["failures"], args.realisations, "realisation")
    flat = summarise(study["runs"], ("controller",))
    summary = {name[0]: entry for name, entry in flat.items()}
    names = [n for n in controllers if n in summary]
    limit = f", {base.heading_constraint} heading limit {base.heading_limit / DEG:g} deg" if base.heading_limit else ""
    if base.command_delay:
        limit += "; every stabiliser one period late (--command-delay 1)"
    print(f"Scenario {_describe(sc)}: {args.realisations} realisation(s) of {args.duration:g} s after "
          f"{base.identification:g} s of open-loop identification; RHC horizon N = {args.horizon}, "
          f"{base.disturbance} disturbance model{limit}; rudder {args.rudder_area or base.rudder.area:g} m^2; "
          f"{wall:.1f} s wall")
    print(format_table(summary, names, args.wide, heading=base.heading_limit is not None))
    if not args.wide and _bound_line(summary, names):
        print(_bound_line(summary, names))
    if "rhc" in names and base.disturbance == "load":
        print(derived_line(sailed))
    for note in (_few_interruptions(summary, args.duration), _heading_wander(summary, names), _little_roll(summary)):
        if note:
            print(note)
    if not cheap_limit:  # realisation 0 failed: the limit was not computed beside it
        try:
            cheap_limit["bound"] = scenario_bound(sc, base, args.rudder_area)
        except ValueError as exc:
            cheap_limit["error"] = exc
    if "bound" in cheap_limit:
        print("Cheap-control limit (thesis eq. 5.8, unlimited rudder): roll RMS reduction <= "
              f"{cheap_limit['bound']:.1f} %")
    else:
        print(f"Cheap-control limit (thesis eq. 5.8): not defined here ({cheap_limit['error']})")
    if base.preview != "none" and "rhc" in summary:
        e = summary["rhc"]
        corr = ", ".join(f"{_fmt('{:.3f}', e.get(f'preview_correlation_{lead:g}s'))} at {lead:g} s"
                         for lead in CORRELATION_LEADS)
        print(f"RHC wave preview: {_describe_preview(base)}; its roll-moment forecast's correlation with the true "
              f"moment: {corr}")
        coverage = radar_coverage(sailed)
        if coverage:
            print(f"The radar {coverage}")
    if base.change_to is not None:
        window = min(AFTER_CHANGE_WINDOW, base.duration - base.change_at)
        parts = []
        for n in names:
            e = summary[n]
            text = f"{n} {_fmt('{:.1f}', e.get('roll_rms_reduction_after_change_pct'))} %"
            if n == "rhc" and base.reidentify:
                t = e.get("reidentification_time_s")
                text += (f" (re-identified {_fmt('{:.1f}', e.get('reidentifications'))}x on average, first switch "
                         f"{_fmt('{:.0f}', t)} s after the change)")
            parts.append(text)
        print(f"After the change to {base.change_to.name} at {base.change_at:g} s, roll RMS reduction over the last "
              f"{window:g} s: " + "; ".join(parts))
    if name == "A" and args.vessel == "naval":  # the slides' figures are the naval vessel's, in case A's sea
        lo, hi = SLIDES_CASE_A["roll_rms_reduction_pct"]
        mlo, mhi = SLIDES_CASE_A["mii_reduction_pct"]
        print(f"Slides, case A on their vessel: {lo:g}-{hi:g} % roll RMS and {mlo:g}-{mhi:g} % MII reduction")
    figures.reductions_bar({n: summary[n] for n in names if n != "open"}, os.path.join(args.out, "reductions.png"),
                           f"Scenario {name}: mean reductions over {args.realisations} realisation(s)")
    print(f"Figures in {os.path.abspath(args.out)}")
    _write_timeseries(args.timeseries, study)
    nested = nest_summary(summarise(study["runs"], ("scenario", "controller", "disturbance", "horizon")))
    _write_json(args.json, {"config": _config_block(args, sailed, argv, scenarios=[name], sea=_sea_block(sc),
                                                    controllers=controllers, horizons=[args.horizon],
                                                    wall_s=wall),
                            "engine": engine.name, "runs": study["runs"], "summary": nested,
                            "failures": study["failures"]})
    return _exit_status(study["failures"], args.realisations, "realisation")



# Fewest open-loop motion induced interruptions, over all realisations, for an MII reduction to be read as one:
# with 10 the count's Poisson error is about a third of it.
FEW_INTERRUPTIONS = 10


def _few_interruptions(summary: dict, duration: float) -> str | None:
    """A note when the MII reductions rest on fewer than ``FEW_INTERRUPTIONS`` open-loop interruptions."""
    entry = summary.get("open") or {}
    rate, n = entry.get("mii_per_min"), entry.get("n", 0)
    if rate is None:
        return None
    count = rate * duration / 60.0 * n
    if count >= FEW_INTERRUPTIONS:
        return None
    return "\n".join(textwrap.wrap(f"MII red rests on {count:.0f} open-loop interruption(s) in {n} x {duration:g} "
                                   "s: too few to compare controllers by (more --realisations or a longer "
                                   "--duration)", 100))


# The wave loads are those of the scenario's heading to the set course (``plant.simulation``: linear seakeeping
# about a mean heading), which stand for the sea the ship meets while its heading stays near that course.
HEADING_WANDER_DEG = 20.0


def _heading_wander(summary: dict, names) -> str | None:
    """A warning when a controller's largest heading deviation exceeds ``HEADING_WANDER_DEG``."""
    far = [(n, summary[n].get("max_abs_heading_deviation_deg")) for n in names]
    far = [(n, v) for n, v in far if v is not None and v > HEADING_WANDER_DEG]
    if not far:
        return None
    rows = ", ".join(f"{n} {v:.0f} deg" for n, v in far)
    return "\n".join(textwrap.wrap(
        f"Warning: the heading left the set course by more than {HEADING_WANDER_DEG:g} deg (max |psi|: {rows}). "
        "The simulated waves keep the scenario's heading to the set course, so these rows' figures are not the "
        "sea the ship would meet; --heading-limit (e.g. 5) keeps the course", 100))


# Open-loop roll RMS below which the reductions compare the sensors' noise and the rudder's own motion, not a
# stabiliser's work: a few times the roll sensor's noise (plant.sensors.motion).
LITTLE_ROLL_DEG = 0.2


def _little_roll(summary: dict) -> str | None:
    """A note when the open loop hardly rolls (below ``LITTLE_ROLL_DEG``): no reduction means much there."""
    rms = (summary.get("open") or {}).get("roll_rms_deg")
    if rms is None or rms >= LITTLE_ROLL_DEG:
        return None
    return "\n".join(textwrap.wrap(
        f"The open loop rolls {rms:.2g} deg RMS, below {LITTLE_ROLL_DEG:g} deg: this sea hardly rolls the ship "
        "(head or following waves?), so the reductions compare noise, not stabilisers", 100))


def add_parser(sub, own: dict) -> None:
    """Add this subcommand's parser to ``sub`` (``own``: the usage line's name, for a wrapping script)."""
    scenario_names = tuple(SCENARIOS)
    run = sub.add_parser("run", help="one scenario, chosen controllers (the default)", formatter_class=_Formatter,
                         epilog=f"{SCENARIO_HELP}.\n{CONTROLLER_HELP}.", **own)
    run.add_argument("--scenario", type=lambda s: _choices_list(scenario_names, upper=True)(s)[0], default=None,
                     help="A, B, C, M (naval vessel) or S1, S2 (container ship), see below; default the hull's "
                          "first (A, S1)")
    run.add_argument("--controllers", type=_choices_list(CONTROLLERS), default=list(CONTROLLERS),
                     help="comma list of " + ", ".join(CONTROLLERS))
    run.add_argument("--horizon", type=_int_at_least(1, MAX_HORIZON), default=None,
                     help="RHC horizon N (samples); default 0.45 natural roll periods of the hull (10 on the naval "
                          "vessel), at least 30 with --heading-limit (rhc.settings)")
    run.add_argument("--bound", action="store_true",
                     help="also compute each realisation's clairvoyant bound (rhc.studies.limits: a QP with one "
                          "rudder command per Ts of the whole record, then nonlinear refinement steps, per "
                          "realisation: several times as long as sailing it with every controller)")
    run.add_argument("--no-yaw-load", action="store_true",
                     help="the RHC's load model carries the wave roll moment only (default: the yaw moment too, a "
                          "second AR load through the hull's yaw column, unless it forecasts the roll worse)")
    run.add_argument("--heading-limit", type=_heading_limit, default=None,
                     help="RHC bound on the predicted heading deviation from the course, in deg, tightened by "
                          "--heading-margin standard deviations of the heading forecast; the horizon is then 30 and "
                          "the solver DAQP (none by default)")
    run.add_argument("--heading-margin", type=_non_negative, default=HEADING_MARGIN,
                     help="with --heading-limit: the bound on the heading j steps ahead is tightened by this many "
                          f"standard deviations of the j-step heading forecast (default {HEADING_MARGIN:g})")
    run.add_argument("--heading-constraint", choices=("soft", "hard"), default="soft",
                     help="soft: slack with an exact penalty (always feasible); hard: infeasible steps fall back")
    run.add_argument("--change-to", type=lambda s: _choices_list(scenario_names, upper=True)(s)[0], default=None,
                     help="the sea changes to this scenario's sea during the evaluation; the ship keeps its "
                          "speed (simulator only)")
    run.add_argument("--change-at", type=_window(0.25), default=None,
                     help="when the sea changes, in s into the evaluation window (with --change-to, which needs it)")
    run.add_argument("--no-reidentify", action="store_true",
                     help="with a sea change: keep the disturbance model identified at the start (default: the RHC "
                          "re-identifies it with the loop closed and switches when it no longer fits)")
    add_command_delay(run, "with 1 every stabiliser runs one period late and the RHC predicts across the "
                           "period (the open loop does not)")
    run.add_argument("--timeseries", default=None, help="folder for per-run CSV time series (created if missing)")
    add_sea(run)
    run.add_argument("--wide", action="store_true", help="every column of the results table (about 240 characters)")
    add_common(run, 5)
    add_disturbance(run, False)
    add_preview(run)
