"""The ``rrs`` command: rudder-roll stabilisation studies from the terminal.

``rrs`` alone means ``rrs run``: scenario A with the open loop, the RHC (N = 10) and the three thesis
comparators on 5 realisations; it prints the results table and writes figures to ``./rrs-results/``.
Subcommands:

- ``rrs run``: one scenario, chosen controllers, options for horizon, realisations, duration, seed;
- ``rrs horizon-study``: the RHC over horizons, scenarios and disturbance models (``benchmarks/horizon_study.py``);
- ``rrs compare``: RHC against the comparators, and the thesis grid (``benchmarks/comparators.py``);
- ``rrs operability``: the operability polar over speeds, headings and sea states (``rhc.studies.operability``);
- ``rrs export``: the RHC of ``rrs run`` as an FMI 2.0 co-simulation FMU (``rhc.export``).

``rrs run`` sails a named scenario or any sea (``--hs``, ``--period``, ``--heading``, ``--speed`` override the
scenario's values). The runs go to a Dask cluster (``--scheduler local``, the default, one worker per core;
``tcp://HOST:PORT`` for a running cluster) or run serially (``--scheduler none``, or ``--workers 1``), with the
same numbers either way (``rhc.studies.engine``).

Every option is checked before any work starts (an error is one line naming the option, exit status 2), and
the output folders are created, or refused, up front. Every subcommand writes the same JSON layout
(``--json``): ``config`` (what was run), ``runs`` (one record per realisation and controller) and ``summary``
(means and standard deviations, nested by scenario, controller, disturbance model and horizon); strict JSON,
``null`` where a value does not exist. Degrees, percent and MII per minute appear only here, in the tables,
the JSON records, the CSV time series and the figures.

The code: ``build_parser`` and ``main`` here, the options, parsers and configuration the subcommands share in
``rhc.studies.cli.options``, the tables, JSON and CSV outputs in ``rhc.studies.cli.output``, and one module per
subcommand (``run``, ``horizon_study``, ``compare``, ``operability``, ``vessels``, ``export``), each with its parser
(``add_parser``) and its command.

Sources: the thesis [Macovez2008], the slides [DeDona2004], the container ship [SonNomoto1981], JONSWAP
[Hasselmann1973], the operability criteria [STANAG4154].
"""

from __future__ import annotations

import argparse
import itertools
import sys
import warnings

from plant.hulls.interface import describe_error, user_frame
from rhc.studies.cli import compare, export, horizon_study, operability, run, vessels
from rhc.studies.cli.options import (
    CONTROLLER_HELP,
    SCENARIO_HELP,
    _Formatter,
    _Parser,
    _prepare_outputs,
    _scenario_names,
    version,
)

__all__ = ["build_parser", "main"]


def build_parser(prog: str = "rrs") -> argparse.ArgumentParser:
    p = _Parser(prog=prog, formatter_class=_Formatter,
                description="Rudder roll stabilisation by receding-horizon control (RHC). Without a subcommand, "
                            "rrs means 'rrs run' with its defaults.",
                epilog=f"{SCENARIO_HELP}.\n{CONTROLLER_HELP}.")
    p.add_argument("--version", action="version", version=f"rrs (rudder-rhc) {version()}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser,
                           metavar="{run,horizon-study,compare,operability,vessels,export}")

    # A benchmark script that wraps one subcommand shows its own name in the usage line.
    own = {} if prog == "rrs" else {"prog": prog}
    for command in (run, horizon_study, compare, operability, vessels, export):
        command.add_parser(sub, own)
    p.commands = sub.choices  # each subcommand's parser, by name: main's error messages read their options
    return p


def main(argv=None, prog: str = "rrs") -> int:
    parser = build_parser(prog)
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"):
        argv = ["run", *argv]
    args, extra = parser.parse_known_args(argv)
    if extra:
        parser.error(_unrecognised(extra, argv, parser.commands[args.command]))
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        return _dispatch(args, argv)


def _unrecognised(extra: list[str], argv: list[str], command: argparse.ArgumentParser) -> str:
    """argparse's "unrecognized arguments", with the reason when they follow an option's value: every option takes
    one value, a list being comma-separated (``--controllers open rhc`` means ``--controllers open,rhc``)."""
    message = f"unrecognized arguments: {' '.join(extra)}"
    words = list(itertools.takewhile(lambda word: not word.startswith("-"), extra))
    # argv[0] is the subcommand, so an option's value is at 2 at the earliest (``--option=value`` there) and the
    # words it was given follow it.
    for i in range(2, len(argv)):
        if not words or argv[i:i + len(words)] != words:
            continue
        before = argv[i - 1]
        option, _, value = before.partition("=") if "=" in before else (argv[i - 2], "", before)
        if not option.startswith("--") or not value or value.startswith("-"):
            continue
        action = next(a for a in command._actions if option in a.option_strings)
        # A parser of a comma list is annotated as returning a list (``options._floats``, ``_choices_list``).
        if str(getattr(action.type, "__annotations__", {}).get("return", "")).startswith("list"):
            return (f"{message} ({option} takes one value; a list is comma-separated, as in "
                    f"{option} {','.join([value, *words])})")
        return f"{message} ({option} takes one value)"
    return message


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A library warning (a short log, a hull's Froude number) as one line, as the errors are."""
    sys.stderr.write(f"rrs: warning: {message}\n")


def _dispatch(args, argv) -> int:
    try:
        if args.command == "vessels":
            return vessels.cmd_vessels(args, argv)
        if getattr(args, "scenarios", "absent") is None:
            args.scenarios = _scenario_names(args)
        if getattr(args, "scenario", "absent") is None:
            args.scenario = _scenario_names(args)[0]
        _prepare_outputs(args)
        command = {"run": run.cmd_run, "horizon-study": horizon_study.cmd_horizon_study, "compare": compare.cmd_compare,
                   "operability": operability.cmd_operability, "export": export.cmd_export}[args.command]
        return command(args, argv)
    except Exception as exc:  # noqa: BLE001 - bad input and a user's hull's own errors: one line, status 2
        inside = user_frame(exc.__traceback__)
        if inside is None and not isinstance(exc, ValueError):
            raise  # a fault of the package itself: its traceback is for its developers
        sys.stderr.write(f"rrs: error: {exc if inside is None else describe_error(exc)}\n")
        return 2
