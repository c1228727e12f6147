"""Studies over many realisations: the horizon study, the comparator study and the thesis grid.

These functions are what ``benchmarks/*.py`` and the ``rrs`` command run. Each realisation is an
independent task (identification, open-loop reference, then the controllers), so the studies run on an
``rhc.studies.engine.Engine`` (a Dask cluster, local by default, or serially); a realisation's seed fixes
everything random in it, so every engine gives the same numbers. Records use degrees, percent and MII per
minute (converted here, at the edge).

Sources: the thesis [Macovez2008], the slides [DeDona2004].
"""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
from scipy import linalg

from plant.hulls.linearize import rudder_to_roll, thesis_rudder_to_roll
from plant.hulls.naval import NavalVessel
from plant.scenarios import SERVICE_SPEED, Scenario, scenario, thesis_grid
from plant.units import to_deg
from rhc.comparators import THESIS_DESIGN_NAMES, sensitivity, thesis_design
from rhc.model import roll_spectrum
from rhc.studies.engine import Engine, TaskFailure
from rhc.studies.experiment import CONTROLLERS, ExperimentConfig, Realisation, RunMeasures, cheap_control_bound
from rhc.studies.limits import clairvoyant_bound
from rhc.studies.preview_feed import CORRELATION_LEADS

RECORD_FIELDS = ("controller", "disturbance", "horizon", "realisation", "roll_rms_deg", "roll_rms_open_deg",
                 "roll_rms_reduction_pct", "mii_per_min", "mii_open_per_min", "mii_reduction_pct", "yaw_rms_deg",
                 "max_abs_heading_deviation_deg", "rudder_rms_deg", "max_abs_rudder_deg", "max_abs_rudder_rate_deg_s",
                 "bound_violations", "fallbacks", "faults")
EXTRA_FIELDS = ("roll_var_reduction_pct", "mii_rice_per_min", "fraction_at_angle_limit", "fraction_at_rate_limit",
                "rro_5deg_pct", "roll_acc_rms_deg_s2", "bound_roll_rms_reduction_pct", "fraction_of_bound",
                "roll_rms_reduction_after_change_pct", "reidentifications", "reidentification_time_s") + tuple(
                    f"preview_correlation_{lead:g}s" for lead in CORRELATION_LEADS)
SLIDES_CASE_A = {"roll_rms_reduction_pct": (55.0, 60.0), "mii_reduction_pct": (80.0, 90.0), "n10_over_n1_pct": 10.0}


def _finite_or_none(x):
    return None if isinstance(x, float) and not math.isfinite(x) else x


def record(m: RunMeasures, horizon: int | None, realisation: int, scenario_name: str,
           disturbance: str | None = None, seed: int | None = None,
           identification_stable: bool | None = None, load_model: str | None = None,
           preview: str | None = None) -> dict:
    """One run as a flat dict in display units (the ``rrs --json`` record).

    ``identification_stable`` says whether the identified disturbance filter of an RHC run was stable (an
    unstable one is scaled to spectral radius 0.995 before use); ``load_model`` which loads the RHC's load
    model carries (``"roll"`` or ``"roll+yaw"``); ``preview`` the RHC's wave-preview sensor
    (``ExperimentConfig.preview``), whose forecast's measured correlation with the true roll moment at each of
    ``CORRELATION_LEADS`` the record carries (``preview_correlation_<lead>s``).
    """
    rhc = m.controller == "rhc"
    rec = {
        "scenario": scenario_name,
        "controller": m.controller,
        "disturbance": disturbance if rhc else None,
        "horizon": horizon if rhc else None,
        "realisation": realisation,
        "realisation_seed": seed,
        "identification_stable": identification_stable if rhc else None,
        "load_model": load_model if rhc else None,
        "preview": preview if rhc else None,
        "roll_rms_deg": float(to_deg(m.roll_rms)),
        "roll_rms_open_deg": float(to_deg(m.roll_rms_open)),
        "roll_rms_reduction_pct": m.roll_rms_reduction_pct,
        "mii_per_min": m.mii_per_min,
        "mii_open_per_min": m.mii_open_per_min,
        "mii_reduction_pct": m.mii_reduction_pct,
        "yaw_rms_deg": float(to_deg(m.yaw_rms)),
        "max_abs_heading_deviation_deg": float(to_deg(m.max_abs_heading_deviation)),
        "rudder_rms_deg": float(to_deg(m.rudder_rms)),
        # 10 significant digits: a rate that holds exactly at the bound is not 20.00000000000003 deg/s.
        "max_abs_rudder_deg": float(f"{to_deg(m.max_abs_rudder):.10g}"),
        "max_abs_rudder_rate_deg_s": float(f"{to_deg(m.max_abs_rudder_rate):.10g}"),
        "bound_violations": m.bound_violations,
        "fallbacks": m.fallbacks,
        "faults": m.faults,
        "roll_var_reduction_pct": m.roll_var_reduction_pct,
        "mii_rice_per_min": m.mii_rice_per_min,
        "fraction_at_angle_limit": m.fraction_at_angle_limit,
        "fraction_at_rate_limit": m.fraction_at_rate_limit,
        "rro_5deg_pct": m.rro_5deg_pct,
        "roll_acc_rms_deg_s2": float(to_deg(m.roll_acc_rms)),
        # A sea-change run (None otherwise): roll over the last 200 s against the open loop in the same waves,
        # and for a re-identifying RHC its switches and the time from the change to the first one after it.
        "roll_rms_reduction_after_change_pct": m.roll_rms_reduction_after_change_pct,
        "reidentifications": m.reidentifications,
        "reidentification_time_s": m.reidentification_time,
    }
    corr = m.preview_correlation or {}
    for lead in CORRELATION_LEADS:
        rec[f"preview_correlation_{lead:g}s"] = corr.get(lead)
    return {k: _finite_or_none(v) for k, v in rec.items()}


def summarise(records: list[dict], key=("controller",)) -> dict:
    """Means (and standard deviations, suffix ``_std``) of the numeric fields, grouped by ``key`` fields.

    A field's mean and (population) SD are over the records where it is finite; with none the mean is None,
    with fewer than two the SD is None (one realisation has no spread to report).

    The result is keyed by tuples of the ``key`` fields' values (``rhc.studies.cli.output.nest_summary`` nests them
    for JSON).
    """
    groups: dict = {}
    for r in records:
        groups.setdefault(tuple(r[k] for k in key), []).append(r)
    out = {}
    for k, rs in groups.items():
        entry = {"n": len(rs)}
        for f in RECORD_FIELDS[4:] + EXTRA_FIELDS:
            vals = np.array([np.nan if r.get(f) is None else r[f] for r in rs], dtype=float)
            ok = vals[np.isfinite(vals)]
            entry[f] = float(ok.mean()) if ok.size else None
            entry[f + "_std"] = float(ok.std()) if ok.size > 1 else None
        entry["bound_violations"] = int(sum(r["bound_violations"] for r in rs))
        entry["fallbacks"] = int(sum(r["fallbacks"] for r in rs))
        entry["faults"] = int(sum(r["faults"] for r in rs))
        out[k] = entry
    return out


def _config(sc: str | Scenario, base: ExperimentConfig | None, rudder_area: float | None) -> ExperimentConfig:
    """``base`` sailing scenario ``sc`` (a name of ``plant.scenarios.SCENARIOS`` or a ``Scenario``)."""
    cfg = replace(base or ExperimentConfig(), scenario=scenario(sc) if isinstance(sc, str) else sc)
    if rudder_area is not None:
        cfg = replace(cfg, rudder=replace(cfg.rudder, area=float(rudder_area)))
    return cfg


def rhc_label(disturbance: str, horizon: int) -> str:
    """Label of an RHC run in a study's results."""
    return f"rhc-{disturbance}-N{horizon}"


def add_bound(recs: list[dict], bound_pct: float) -> None:
    """Put the realisation's clairvoyant bound beside each record, with the controller's fraction of it."""
    for rec in recs:
        rec["bound_roll_rms_reduction_pct"] = bound_pct
        red = rec["roll_rms_reduction_pct"]
        rec["fraction_of_bound"] = None if red is None or bound_pct <= 0 else red / bound_pct


def _realisation_task(args) -> tuple[list[dict], dict]:
    sc, seed, index, controllers, horizons, disturbances, base, rudder_area, keep, bound = args
    cfg = _config(sc, base, rudder_area)
    scenario_name = cfg.scenario.name
    real = Realisation(cfg, seed)
    real.evaluate("open")
    recs = [record(real.measures("open"), None, index, scenario_name, seed=seed)]
    for name in controllers:
        if name == "open":
            continue
        if name == "rhc":
            for d in disturbances:
                for N in horizons:
                    label = rhc_label(d, N)
                    real.evaluate("rhc", horizon=N, label=label, disturbance=d)
                    est = real.estimator(d)
                    kind = None if d == "slides" else ("roll+yaw" if est.n_loads == 2 else "roll")
                    recs.append(record(real.measures(label), N, index, scenario_name, d, seed,
                                       bool(est.is_stable), kind, cfg.preview))
        else:
            real.evaluate(name)
            recs.append(record(real.measures(name), None, index, scenario_name, seed=seed))
    if bound:
        add_bound(recs, clairvoyant_bound(real).reduction_pct)
    kept = dict(real.results) if keep == "all" or (keep == "first" and index == 0) else {}
    model = None
    if index == 0 and "rhc" in controllers:
        ctrl = real.controller("rhc")
        est = real.estimator(cfg.disturbance)
        omega = np.linspace(0.05, 3.0, 300)
        model = {"disturbance": cfg.disturbance, "omega": omega,
                 "roll_psd": roll_spectrum(ctrl.model, est.process_noise_covariance(), omega)}
    wall = {k: v for k, v in real.wall_time.items()}
    return recs, {"results": kept, "wall": wall, "model": model}


def run_study(scenarios=("A",), controllers=CONTROLLERS, horizons=None, realisations: int = 5, seed: int = 0,
              workers: int | None = None, base: ExperimentConfig | None = None, rudder_area: float | None = None,
              keep_results: str = "none", progress=None, disturbances=None, bound: bool = False,
              scheduler: str = "local", engine: Engine | None = None, on_realisation=None) -> dict:
    """Run ``controllers`` (RHC at each horizon and disturbance model) on ``realisations`` realisations (5 by
    default) of each of ``scenarios`` (case A by default).

    ``disturbances`` defaults to the base config's model and ``horizons`` to its ``rhc_horizon``; summary keys
    are tuples ``(scenario, controller, disturbance, horizon)`` (``None`` for the last two of a comparator).
    With ``bound`` every record carries the realisation's clairvoyant bound (``rhc.studies.limits``).
    Realisation ``i`` of every scenario uses seed ``seed + i``. The tasks run on ``engine`` if given, else
    on ``Engine(scheduler, workers)`` (``rhc.studies.engine``); ``workers=1`` with the local scheduler runs
    in this process (a one-worker cluster would only add its start-up). Returns ``{"runs": [...],
    "summary": {...}, "results": {...}, "models": {...}, "wall": [...], "failures": [...]}``;
    ``keep_results`` ("none", "first" or "all") says whose time series are kept in ``results``, ``models``
    holds the identified disturbance model's roll spectrum of realisation 0 per scenario, and ``failures``
    one ``{"scenario", "realisation", "error"}`` per realisation whose task raised (its runs are missing).
    ``on_realisation(scenario, index, results, model)`` is called in this process as each realisation comes
    back (``results`` and ``model`` as they will appear in ``results`` and ``models``), so that a caller can
    draw realisation 0 while the others still run.
    """
    if realisations < 1:
        raise ValueError(f"realisations must be >= 1, got {realisations}")
    if keep_results not in ("none", "first", "all"):
        raise ValueError(f"keep_results must be 'none', 'first' or 'all', got {keep_results!r}")
    for sc in scenarios:
        if isinstance(sc, str):
            scenario(sc)  # raises for an unknown name before any work starts
    base = base or ExperimentConfig()
    disturbances = tuple(disturbances or (base.disturbance,))
    horizons = tuple(horizons or (base.rhc_horizon,))
    tasks = [(name, seed + i, i, tuple(controllers), tuple(horizons), disturbances, base, rudder_area, keep_results,
              bound) for name in scenarios for i in range(realisations)]
    def arrived(i: int, out) -> None:
        if on_realisation is not None and not isinstance(out, TaskFailure):
            on_realisation(_scenario_name(tasks[i][0]), tasks[i][2], out[1]["results"], out[1]["model"])

    if engine is not None:
        outs = engine.map(_realisation_task, tasks, progress, arrived)
    else:
        if workers == 1 and scheduler == "local":
            scheduler = "none"
        with Engine(scheduler, workers) as eng:
            outs = eng.map(_realisation_task, tasks, progress, arrived)
    failures = [{"scenario": _scenario_name(t[0]), "realisation": t[2], "error": o.error}
                for t, o in zip(tasks, outs, strict=True) if isinstance(o, TaskFailure)]
    done = [(t, o) for t, o in zip(tasks, outs, strict=True) if not isinstance(o, TaskFailure)]
    runs = [r for _, (recs, _) in done for r in recs]
    results = {(_scenario_name(t[0]), t[2]): o["results"] for t, (_, o) in done}
    models = {_scenario_name(t[0]): o["model"] for t, (_, o) in done if o["model"] is not None}
    key = ("scenario", "controller", "disturbance", "horizon")
    return {"runs": runs, "summary": summarise(runs, key), "results": results, "models": models,
            "wall": [o["wall"] for _, (_, o) in done], "failures": failures}


def _scenario_name(sc) -> str:
    return sc if isinstance(sc, str) else sc.name


def scenario_bound(scenario_name: str | Scenario, base: ExperimentConfig | None = None,
                   rudder_area: float | None = None) -> float:
    """Best roll RMS reduction (%) any linear controller with unlimited rudder could reach (equation 5.8 of the
    thesis)."""
    return 100.0 * (1.0 - math.sqrt(cheap_control_bound(_config(scenario_name, base, rudder_area))))


# Thesis tables 5.1-6.6: (RMS reduction %, variance reduction %) per (period, heading).
THESIS_TABLES = {
    "cheap": {(6, "quartering"): (12, 21), (6, "beam"): (65, 88), (6, "bow"): (26, 45), (6, "head"): (14, 25),
              (8, "quartering"): (18, 33), (8, "beam"): (66, 88), (8, "bow"): (63, 86), (8, "head"): (57, 81),
              (10, "quartering"): (10, 18), (10, "beam"): (57, 81), (10, "bow"): (68, 90), (10, "head"): (67, 89)},
    "notch": {(6, "quartering"): (21, 37), (6, "beam"): (60, 84), (6, "bow"): (36, 54), (6, "head"): (21, 38),
              (8, "quartering"): (25, 44), (8, "beam"): (61, 84), (8, "bow"): (57, 82), (8, "head"): (53, 78),
              (10, "quartering"): (19, 35), (10, "beam"): (56, 81), (10, "bow"): (62, 85), (10, "head"): (61, 85)},
    "double-notch": {(6, "quartering"): (34, 56), (6, "beam"): (56, 81), (6, "bow"): (43, 68),
                     (6, "head"): (33, 56), (8, "quartering"): (36, 59), (8, "beam"): (55, 80),
                     (8, "bow"): (55, 80), (8, "head"): (54, 79), (10, "quartering"): (32, 54),
                     (10, "beam"): (52, 76), (10, "bow"): (55, 80), (10, "head"): (56, 81)},
}


def _h2_squared(tf: control.TransferFunction) -> float:
    ss = control.ss(tf)
    P = linalg.solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
    return float((ss.C @ P @ ss.C.T)[0, 0])


def thesis_grid_table(vessel=None, rudder=None,
                      speed: float = SERVICE_SPEED) -> list[dict]:
    """The thesis grid: ours beside tables 5.1-6.6 for each cell.

    Each cell's roll disturbance is ``H(s)`` of thesis eq. 3.13 (``lambda = 0.25``, ``w0`` the encounter
    frequency) added at the plant's output; the variance with a controller is ``||S H||_2^2`` and without
    ``||H||_2^2`` (Lyapunov equations), so the reductions are exact for the linear, unsaturated loop. The
    controllers are the thesis designs (eq. 5.29, 6.10, 6.19 on eq. 2.13), run on eq. 2.13 (``var_pct``,
    ``rms_pct``) and on our hull's linearisation at ``speed`` (``hull_var_pct``). The tables' "RMS" column
    reads as a variance reduction, ``1 - var_closed / var_open``. ``narrowband_rms_pct`` is the limit of a
    sinusoidal disturbance at ``w0``, ``100 (1 - |S(j w0)|)``.
    """
    G = thesis_rudder_to_roll()
    vessel = vessel or NavalVessel()
    ours = rudder_to_roll(vessel, rudder or vessel.default_rudder(), speed)
    designs = {k: thesis_design(k, G)[0] for k in THESIS_DESIGN_NAMES}
    sens = {k: sensitivity(C, G) for k, C in designs.items()}
    sens_hull = {k: sensitivity(C, ours) for k, C in designs.items()}
    rows = []
    for case in thesis_grid():
        H = case.disturbance_filter()
        off = _h2_squared(H)
        row = {"period_s": case.period, "heading": case.heading_name, "omega_e": case.omega_e}
        for name, S in sens.items():
            ratio = _h2_squared(S * H) / off
            printed = THESIS_TABLES[name][(int(case.period), case.heading_name)]
            narrow = 100 * (1 - abs(complex(S(1j * case.omega_e))))
            row[name] = {"rms_pct": 100 * (1 - math.sqrt(ratio)), "var_pct": 100 * (1 - ratio),
                         "hull_var_pct": 100 * (1 - _h2_squared(sens_hull[name] * H) / off),
                         "narrowband_rms_pct": narrow, "thesis_rms_pct": printed[0], "thesis_var_pct": printed[1]}
        rows.append(row)
    return rows
