"""Shared entry of the study benchmarks: run an ``rrs`` subcommand with results under benchmarks/results."""

import os
import sys

from rhc.studies.cli import main

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def run(command: str, name: str, quick: list[str]) -> int:
    """``rrs <command> <args>`` with ``--json``/``--out`` defaulting to benchmarks/results/<name>.

    ``--quick`` stands for the arguments ``quick`` (a run small enough for the test that guards the script).
    """
    args = sys.argv[1:]
    if "--quick" in args:
        args = [a for a in args if a != "--quick"] + quick
    if "--json" not in args:
        args += ["--json", os.path.join(RESULTS, f"{name}.json")]
    if "--out" not in args:
        args += ["--out", RESULTS]
    return main([command, *args], prog=os.path.basename(sys.argv[0]))
