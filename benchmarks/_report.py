"""Shared ending of the benchmarks that compare rows against goals: the JSON of the rows and their summary."""

import argparse
import json
import os

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def write_report(out: str, name: str, quick: bool, seed: int, rows: list[dict], summary: dict) -> str:
    """Write ``{"quick", "seed", "rows", **summary}`` to ``<out>/<name>.json``; returns the path."""
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, f"{name}.json")
    with open(path, "w") as fh:
        json.dump({"quick": quick, "seed": seed, "rows": rows, **summary}, fh, indent=1)
    return path


def realisation_parser(prog: str, doc: str, realisations: int, quick: str) -> argparse.ArgumentParser:
    """The options of a benchmark over realisations: ``--realisations`` (default ``realisations``), ``--seed``
    (the first, 0), ``--quick`` (help ``quick``: what the test runs) and ``--out`` (benchmarks/results)."""
    p = argparse.ArgumentParser(prog=prog, description=doc.split("\n")[0])
    p.add_argument("--realisations", type=int, default=realisations,
                   help=f"realisations per configuration (default {realisations})")
    p.add_argument("--seed", type=int, default=0, help="first seed (default 0)")
    p.add_argument("--quick", action="store_true", help=f"{quick} (what the test runs)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    return p
