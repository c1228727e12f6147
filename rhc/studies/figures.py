"""Figures of the studies (matplotlib, Agg backend, PNG files); angles shown in degrees."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from plant.simulation import SimulationResult  # noqa: E402
from plant.units import to_deg  # noqa: E402


def time_series(open_res: SimulationResult, closed_res: SimulationResult, path, title: str = "") -> None:
    """The slides' five-panel figure (pages 45-49): roll, roll rate, roll acceleration, yaw and rudder."""
    panels = [("Roll [deg]", lambda r: r.roll), ("Roll rate [deg/s]", lambda r: r.roll_rate),
              ("Roll acc [deg/s$^2$]", lambda r: r.roll_acceleration), ("Yaw [deg]", lambda r: r.yaw),
              ("Rudder [deg]", lambda r: r.delta)]
    fig, axes = plt.subplots(5, 1, figsize=(9, 10), sharex=True)
    for ax, (label, get) in zip(axes, panels, strict=True):
        ax.plot(open_res.t, to_deg(get(open_res)), color="0.6", lw=0.8, label="Open loop")
        ax.plot(closed_res.t, to_deg(get(closed_res)), color="C0", lw=0.9, label="Closed")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", ncol=2, fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def reductions_bar(summary: dict, path, title: str = "") -> None:
    """Bar chart of roll RMS and MII reductions (mean +- standard deviation) per controller."""
    names = list(summary)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(8, 4))
    for k, (field, label) in enumerate((("roll_rms_reduction_pct", "Roll RMS"), ("mii_reduction_pct", "MII"))):
        vals = [summary[n][field] if summary[n][field] is not None else np.nan for n in names]
        errs = [summary[n].get(field + "_std") or 0.0 for n in names]
        ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, yerr=errs, label=label, capsize=3)
    ax.set_xticks(x, names)
    ax.set_ylabel("reduction [%]")
    ax.axhline(0, color="k", lw=0.6)
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def horizon_curves(summary: dict, scenarios, horizons, path, disturbances=("load",)) -> None:
    """Roll RMS reduction of the RHC versus horizon N, one curve per scenario and disturbance model.

    Error bars are one standard deviation over the realisations.
    """
    fig, ax = plt.subplots(figsize=(7, 4))
    for sc in scenarios:
        for d, style in zip(disturbances, ("-", "--"), strict=False):
            m = [summary[f"{sc} rhc {d} {N}"]["roll_rms_reduction_pct"] for N in horizons]
            s = [summary[f"{sc} rhc {d} {N}"]["roll_rms_reduction_pct_std"] or 0.0 for N in horizons]
            ax.errorbar(horizons, m, yerr=s, marker="o", capsize=3, linestyle=style, label=f"case {sc}, {d} model")
    ax.set_xlabel("horizon N [samples of 0.25 s]")
    ax.set_ylabel("roll RMS reduction [%]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
