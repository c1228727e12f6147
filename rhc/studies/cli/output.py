"""What the ``rrs`` subcommands print and write: the results tables, the progress bar, the JSON and CSV
outputs, the failures and the exit status.
"""

from __future__ import annotations

import json
import math
import os
import sys
import textwrap

from plant.units import DEG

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
    ("max_abs_heading_deviation_deg", "max |psi| [deg]", "{:>8.2f}"),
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

# The default table (within 100 columns): a name and a unit line per column; ``--wide`` prints TABLE_COLUMNS.
NARROW_COLUMNS = (
    ("roll_rms_deg", "roll RMS", "[deg]", "{:.2f}"),
    ("roll_rms_reduction_pct", "roll red", "[%]", "{:.1f}"),
    ("mii_reduction_pct", "MII red", "[%]", "{:.1f}"),
    ("yaw_rms_deg", "yaw RMS", "[deg]", "{:.2f}"),
    ("max_abs_heading_deviation_deg", "max |psi|", "[deg]", "{:.2f}"),
    ("max_abs_rudder_deg", "max rud", "[deg]", "{:.2f}"),
    ("max_abs_rudder_rate_deg_s", "max rate", "[deg/s]", "{:.2f}"),
    ("bound_violations", "viol", "", "{:d}"),
    ("fallbacks", "fallbacks", "", "{:d}"),
)

LEGEND = {
    "roll RMS": "roll RMS over the evaluation window",
    "roll red": "its reduction against the open loop in the same waves",
    "MII red": "reduction of the motion induced interruptions per minute at the hull's deck point (n/a: none in "
               "the open loop, nothing to reduce)",
    "yaw RMS": "yaw RMS about the course",
    "max |psi|": "largest heading deviation from the course",
    "max rud": "largest rudder angle",
    "max rate": "largest rudder rate",
    "viol": "commands outside the rudder bounds (the steering machinery clips them; the open loop's are its "
            "course autopilot's)",
    "fallbacks": "steps where the QP hit its budget or failed and the safe command was used",
}

WIDE_LEGEND = ("open: the open loop's value in the same waves; MII/min: motion induced interruptions per minute at "
               "the deck point; MII Rice: the same from Rice's formula on the lateral force's spectrum (a check on "
               "the count); at rate lim: fraction of the time at the rate limit; faults: events the controller "
               "absorbed (rejected measurements, solver failures)")


def _fmt(fmt: str, value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a".rjust(len(fmt.format(0)))
    if "d" in fmt:
        value = int(value)
    return fmt.format(value)



def format_table(summary: dict, names, wide: bool = True, heading: bool = True) -> str:
    """The results table (means over realisations), one row per controller (with the bound if computed).

    Parameters
    ----------
    summary : dict
        ``summarise`` by controller.
    names : list of str
        The controllers, in row order.
    wide : bool
        Every column (``TABLE_COLUMNS``, about 240 characters) with the legend of those the narrow table
        leaves out; else the columns a person reads first (``NARROW_COLUMNS``, within 100 characters), with a
        legend.
    heading : bool
        With ``wide=False``: whether the largest heading deviation is shown (with a heading limit).

    Returns
    -------
    str
        The table's lines.
    """
    if not wide:
        return _narrow_table(summary, names, heading)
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
    lines += textwrap.wrap(WIDE_LEGEND, len(header))
    return "\n".join(lines)



def _narrow_table(summary: dict, names, heading: bool) -> str:
    columns = [c for c in NARROW_COLUMNS if heading or c[0] != "max_abs_heading_deviation_deg"]
    first = max(len("controller"), *(len(n) for n in names)) if names else len("controller")
    widths = [max(len(head), len(unit), 6) for _, head, unit, _ in columns]
    pairs = list(zip(columns, widths, strict=True))
    lines = ["  ".join(["controller".ljust(first)] + [h.rjust(w) for (_, h, _, _), w in pairs]),
             "  ".join([" " * first] + [u.rjust(w) for (_, _, u, _), w in pairs]).rstrip()]
    lines.append("-" * len(lines[0]))
    for name in names:
        cells = [name.ljust(first)]
        for (key, _, _, fmt), w in pairs:
            value = summary[name].get(key)
            cells.append(("n/a" if value is None or (isinstance(value, float) and not math.isfinite(value))
                          else fmt.format(int(value) if "d" in fmt else value)).rjust(w))
        lines.append("  ".join(cells))
    legend = "; ".join(f"{head}: {LEGEND[head]}" for _, head, _, _ in columns)
    lines += textwrap.wrap(legend + " (--wide: every column)", 100)
    return "\n".join(lines)



def _bound_line(summary: dict, names) -> str | None:
    """The clairvoyant bound and each controller's share of it (the narrow table leaves them out)."""
    bound = [summary[n].get("bound_roll_rms_reduction_pct") for n in names]
    if all(b is None for b in bound):
        return None
    share = ", ".join(f"{n} {_fmt('{:.1%}', summary[n].get('fraction_of_bound'))}" for n in names if n != "open")
    mean = next(b for b in bound if b is not None)
    return "\n".join(textwrap.wrap(f"Clairvoyant bound (exact loads, both rudder bounds): {mean:.1f} % roll RMS "
                                   f"reduction; share of it reached: {share}", 100))



def _progress(total: int, unit: str = "realisation"):
    """A tqdm bar on a terminal; nothing when stderr is redirected (no bar characters in logs)."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=total, unit=unit, file=sys.stderr)

    def update(done: int, _total: int) -> None:
        bar.update(done - bar.n)
        if done == total:
            bar.close()
    return update



def _exit_status(failures: list[dict], total: int, unit: str) -> int:
    """0, or 2 when any task failed (each listed by ``_report_failures``): a status scripts can trust."""
    if not failures:
        return 0
    sys.stderr.write(f"rrs: error: {len(failures)} of {total} {unit}s failed (listed above); the results leave "
                     f"them out\n")
    return 2



def _warn_few(realisations: int) -> None:
    if realisations < 3:
        sys.stderr.write(f"rrs: warning: {realisations} realisation(s) per cell: a cell's mean is noise-dominated "
                         f"(the RHC can look worse than the open loop); give --realisations 3 or more\n")



def nest_summary(flat: dict) -> dict:
    """``{(scenario, controller, disturbance, horizon): entry}`` as nested objects: ``summary[scenario][controller]``
    for the open loop and the comparators, ``summary[scenario]["rhc"][disturbance][horizon]`` for the RHC."""
    out: dict = {}
    for (sc, ctrl, dist, N), entry in flat.items():
        node = out.setdefault(sc, {})
        if ctrl == "rhc":
            node.setdefault("rhc", {}).setdefault(dist, {})[str(N)] = entry
        else:
            node[ctrl] = entry
    return out



def _strict(obj):
    """NaN and inf as null, recursively (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_strict(v) for v in obj]
    return obj



def _write_json(path, payload) -> None:
    if path:
        with open(path, "w") as fh:
            json.dump(_strict(payload), fh, indent=1, allow_nan=False)
        print(f"JSON in {os.path.abspath(path)}")



def _write_timeseries(folder, study: dict) -> None:
    """One CSV per run: time, roll, roll rate, yaw, rudder command and angle (degrees, seconds)."""
    if not folder:
        return
    import numpy as np

    n = 0
    for (sc, index), results in study["results"].items():
        for label, res in results.items():
            sub = max(1, int(round((res.t_ctrl[1] - res.t_ctrl[0]) / (res.t[1] - res.t[0])))) if res.t_ctrl.size > 1 \
                else 1
            command = np.append(np.repeat(res.command, sub), res.command[-1])[: res.t.size]
            cols = np.column_stack([res.t, res.roll / DEG, res.roll_rate / DEG, res.yaw / DEG, command / DEG,
                                    res.delta / DEG])
            path = os.path.join(folder, f"{sc}_r{index}_{label}.csv")
            np.savetxt(path, cols, delimiter=",", fmt="%.6g", comments="",
                       header="t_s,roll_deg,roll_rate_deg_s,yaw_deg,rudder_command_deg,rudder_angle_deg")
            n += 1
    print(f"{n} time series (CSV) in {os.path.abspath(folder)}")



def _report_failures(failures: list[dict]) -> None:
    for f in failures:
        where = ", ".join(f"{k} {v}" for k, v in f.items() if k != "error")
        sys.stderr.write(f"rrs: a task failed ({where}): {f['error']}\n")
