"""Figures of the studies (matplotlib, PNG files); angles shown in degrees.

The Agg backend is chosen when this module is imported by ``rrs`` (``matplotlib.use`` only if no backend
was picked yet by the caller), so that importing the controller library never touches matplotlib. The
figures of ``rrs run`` have fixed margins: ``tight_layout`` measured every tick label and cost 0.4 s of the
0.75 s of a time-series figure.

Sources: the thesis [Macovez2008], the slides [DeDona2004].
"""

from __future__ import annotations

import matplotlib

if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
    matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

from plant.simulation import SimulationResult  # noqa: E402
from plant.units import DEG, to_deg  # noqa: E402

# Fast PNG compression: zlib's default level took a third of a time-series figure's 0.55 s; level 1 makes
# files about a third larger.
PNG = {"compress_level": 1}


def time_series(open_res: SimulationResult, closed_res: SimulationResult, path, title: str = "",
                name: str = "closed loop", u_max: float = 25 * DEG, rate: float = 20 * DEG) -> None:
    """Roll, roll rate, yaw, rudder (commanded and actual, with the angle bound) and rudder rate (with its
    bound), open loop against controller ``name`` (the slides' figures, pages 45-49)."""
    fig, axes = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    for ax, label, get in ((axes[0], "roll [deg]", lambda r: r.roll), (axes[1], "roll rate [deg/s]",
                                                                         lambda r: r.roll_rate),
                           (axes[2], "yaw [deg]", lambda r: r.yaw)):
        ax.plot(open_res.t, to_deg(get(open_res)), color="0.6", lw=0.8, label="open loop (autopilot)")
        ax.plot(closed_res.t, to_deg(get(closed_res)), color="C0", lw=0.9, label=name)
        ax.set_ylabel(label)
    ax = axes[3]
    ax.step(closed_res.t_ctrl, to_deg(closed_res.command), where="post", color="C1", lw=0.8,
            label=f"{name}: commanded")
    ax.plot(closed_res.t, to_deg(closed_res.delta), color="C0", lw=0.9, label=f"{name}: actual")
    for s in (-1, 1):
        ax.axhline(s * to_deg(u_max), color="k", ls="--", lw=0.7)
    ax.set_ylabel("rudder [deg]")
    ax.legend(loc="upper right", ncol=2, fontsize=8)
    ax = axes[4]
    ax.plot(closed_res.t, to_deg(closed_res.delta_rate), color="C0", lw=0.8, label=f"{name}: actual rate")
    for s in (-1, 1):
        ax.axhline(s * to_deg(rate), color="k", ls="--", lw=0.7)
    ax.set_ylabel("rudder rate [deg/s]")
    ax.set_xlabel("time [s]")
    axes[0].legend(loc="upper right", ncol=2, fontsize=8)
    axes[3].text(0.01, 0.9, f"dashed: +-{to_deg(u_max):g} deg", transform=axes[3].transAxes, fontsize=8)
    axes[4].text(0.01, 0.9, f"dashed: +-{to_deg(rate):g} deg/s", transform=axes[4].transAxes, fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.965, bottom=0.045, hspace=0.12)
    fig.savefig(path, dpi=100, pil_kwargs=PNG)
    plt.close(fig)


def roll_spectra(runs: dict, path, model: dict | None = None, title: str = "") -> None:
    """Welch roll spectra of each run (open loop and controllers), and the identified model's spectrum."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, res in runs.items():
        fs = 1.0 / (res.t[1] - res.t[0])
        f, S = signal.welch(to_deg(res.roll), fs=fs, nperseg=min(2048, res.t.size))
        w = 2 * np.pi * f
        keep = (w > 0.05) & (w < 3.0)
        ax.semilogy(w[keep], S[keep] / (2 * np.pi), lw=1.3 if name == "open" else 0.9,
                    color="0.4" if name == "open" else None, label=name)
    if model is not None:
        ax.semilogy(model["omega"], model["roll_psd"] / DEG**2, "k--", lw=1,
                    label=f"identified {model['disturbance']} model (open loop)")
    ax.set_xlabel("encounter frequency [rad/s]")
    ax.set_ylabel("roll PSD [deg$^2$ s/rad]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.93, bottom=0.12)
    fig.savefig(path, dpi=110, pil_kwargs=PNG)
    plt.close(fig)


def reductions_bar(summary: dict, path, title: str = "") -> None:
    """Bar chart of roll RMS and MII reductions (mean, error bar 1 SD over realisations, cut at 100 %) per
    controller, and the clairvoyant bound's mean roll RMS reduction where the summary holds it."""
    names = list(summary)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(8, 4))
    for k, (field, label) in enumerate((("roll_rms_reduction_pct", "Roll RMS"), ("mii_reduction_pct", "MII"))):
        vals = np.array([summary[n][field] if summary[n][field] is not None else np.nan for n in names], float)
        errs = np.array([summary[n].get(field + "_std") or 0.0 for n in names], float)
        # A reduction cannot pass 100 %: the bar's upper arm stops there.
        upper = np.minimum(errs, np.maximum(100.0 - np.nan_to_num(vals), 0.0))
        ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, yerr=np.vstack([errs, upper]), label=label, capsize=3)
    bounds = [summary[n].get("bound_roll_rms_reduction_pct") for n in names]
    if bounds and all(b is not None for b in bounds):
        ax.axhline(float(np.mean(bounds)), color="k", ls=":", lw=1.2, label="clairvoyant bound (roll RMS)")
    ax.set_xticks(x, names)
    ax.set_ylabel("reduction [%] (error bar: 1 SD)")
    ax.axhline(0, color="k", lw=0.6)
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    ax.set_title(title)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.92, bottom=0.08)
    fig.savefig(path, dpi=110, pil_kwargs=PNG)
    plt.close(fig)


def horizon_curves(summary: dict, scenarios, horizons, path, disturbances=("load",), realisations: int = 0) -> None:
    """Roll RMS and MII reductions of the RHC versus horizon N, per scenario and disturbance model.

    ``summary`` is keyed by ``(scenario, "rhc", disturbance, N)``; error bars are one standard deviation over
    the realisations.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, field, label in ((axes[0], "roll_rms_reduction_pct", "roll RMS reduction [%]"),
                             (axes[1], "mii_reduction_pct", "MII reduction [%]")):
        for i, sc in enumerate(scenarios):
            for d, style in zip(disturbances, ("-", "--"), strict=False):
                entries = [summary[(sc, "rhc", d, N)] for N in horizons]
                m = [np.nan if e[field] is None else e[field] for e in entries]
                s = [e.get(field + "_std") or 0.0 for e in entries]
                ax.errorbar(horizons, m, yerr=s, marker="o", capsize=3, linestyle=style, color=f"C{i}",
                            label=f"case {sc}, {d} model")
        ax.set_xscale("log")
        ax.set_xticks(horizons, [str(N) for N in horizons])
        ax.set_xlabel("horizon N [samples of 0.25 s]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    n = f" over {realisations} realisations" if realisations else ""
    fig.suptitle(f"RHC versus horizon: mean, error bar 1 SD{n} (MII: n/a where the open loop has none)")
    fig.tight_layout()
    fig.savefig(path, dpi=110, pil_kwargs=PNG)
    plt.close(fig)


def thesis_grid(grid: list[dict], path) -> None:
    """The thesis designs' variance reduction through our hull against the thesis tables 5.1-6.6."""
    names = ("cheap", "notch", "double-notch")
    fig, axes = plt.subplots(1, 3, figsize=(12, 4), sharey=True)
    for ax, name in zip(axes, names, strict=True):
        ours = [row[name]["hull_var_pct"] for row in grid]
        theirs = [row[name]["thesis_rms_pct"] for row in grid]
        for heading, marker in (("quartering", "v"), ("beam", "o"), ("bow", "^"), ("head", "s")):
            idx = [i for i, row in enumerate(grid) if row["heading"] == heading]
            ax.scatter([theirs[i] for i in idx], [ours[i] for i in idx], marker=marker, label=heading)
        ax.plot([0, 100], [0, 100], "k--", lw=0.7)
        ax.set_title(name)
        ax.set_xlabel("thesis tables, \"RMS\" [%]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("ours through our hull, 1 - var_closed/var_open [%]")
    axes[0].legend(fontsize=8)
    fig.suptitle("Thesis grid (periods 6/8/10 s): the thesis designs through our hull against the printed tables")
    fig.tight_layout()
    fig.savefig(path, dpi=110, pil_kwargs=PNG)
    plt.close(fig)


def operability_polar(cells: list[dict], path, criteria_roll_deg: float = 4.0) -> None:
    """Operability polars: heading around (0 deg following at the top, mirrored to 360), speed as radius.

    One column per controller and two rows per sea state: roll RMS (colour, the roll criterion as the
    colour bar's tick) and the operable cells (green) against the inoperable ones (red).
    """
    names = list(dict.fromkeys(c["controller"] for c in cells))
    seas = sorted({c["hs_m"] for c in cells})
    vmax = max(c["roll_rms_deg"] for c in cells) or 1.0
    fig, axes = plt.subplots(2 * len(seas), len(names), subplot_kw={"projection": "polar"},
                             figsize=(3.6 * len(names), 3.6 * 2 * len(seas)), squeeze=False)
    for i, hs in enumerate(seas):
        for j, name in enumerate(names):
            sub = [c for c in cells if c["controller"] == name and c["hs_m"] == hs]
            th = np.radians([c["heading_deg"] for c in sub])
            th = np.concatenate((th, 2 * np.pi - th))
            rad = np.tile([c["speed_kn"] for c in sub], 2)
            roll = np.tile([c["roll_rms_deg"] for c in sub], 2)
            ok = np.tile([c["operable"] for c in sub], 2)
            for row, ax in enumerate((axes[2 * i, j], axes[2 * i + 1, j])):
                ax.set_theta_zero_location("N")
                ax.set_theta_direction(-1)
                if row == 0:
                    sc = ax.scatter(th, rad, c=roll, cmap="viridis", vmin=0, vmax=vmax, s=40)
                    ax.set_title(f"{name}: roll RMS [deg], Hs {hs:g} m", fontsize=9)
                else:
                    ax.scatter(th[ok], rad[ok], color="tab:green", s=40, label="operable")
                    ax.scatter(th[~ok], rad[~ok], color="tab:red", marker="x", s=40, label="not operable")
                    share = 100 * np.mean(ok) if ok.size else 0.0
                    ax.set_title(f"{name}: operable cells ({share:.0f} %), Hs {hs:g} m", fontsize=9)
                ax.set_rlim(0, max(rad) * 1.1 if rad.size else 1)
                ax.tick_params(labelsize=7)
            cbar = fig.colorbar(sc, ax=axes[2 * i, j], shrink=0.7, pad=0.1)
            cbar.ax.axhline(criteria_roll_deg, color="r", lw=1.5)
    axes[1, 0].legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.25, -0.2))
    fig.suptitle("Operability: heading from the stern (0 following, 180 head seas), radius speed [kn]", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
