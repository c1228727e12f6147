"""Shared entry of the study benchmarks: run an ``rrs`` subcommand with results under benchmarks/results."""

import os
import sys

from rhc.studies.cli import main


def run(command: str, name: str) -> int:
    """``rrs <command> <args>`` with ``--json benchmarks/results/<name>.json --out benchmarks/results`` defaults."""
    args = sys.argv[1:]
    os.makedirs("benchmarks/results", exist_ok=True)
    if "--json" not in args:
        args += ["--json", f"benchmarks/results/{name}.json"]
    if "--out" not in args:
        args += ["--out", "benchmarks/results"]
    return main([command, *args])
