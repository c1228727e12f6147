"""Every benchmark script runs in its --quick mode and writes its JSON (a refactor cannot silently break one).

Timings are not asserted (the machine is shared); what each JSON says is checked against what must hold of
it whatever the machine: a summary equal to its rows recomputed here, a bound no controller beats, a
constraint that can only cost, no bound violations. The scripts whose --quick output carries a further claim
have their own tests (prediction error, fault soak, step timing).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
QUICK = {
    "closed_loop_timing.py": "closed_loop_timing.json",
    "seaway_timing.py": "seaway_timing.json",
    "solver_timing.py": "solver_timing.json",
    "tune_weights.py": "tune_weights.json",
    "loss_decomposition.py": "loss_decomposition.json",
    "horizon_study.py": "horizon_study.json",
    "comparators.py": "comparators.json",
    "operability_scaling.py": "operability_scaling.json",
    "rrs_wall.py": "rrs_wall.json",
    "heading_limit.py": "heading_limit.json",
    "sea_change.py": "sea_change.json",
    "load_models.py": "load_models.json",
    "step_latency.py": "step_latency.json",
    "mutation_score.py": "mutation_score_quick.json",
    "preview_study.py": "preview_study.json",
    "preview_error.py": "preview_error.json",
    "preview_timing.py": "preview_timing.json",
    "hull_constants.py": "hull_constants.json",
    "hull_generality.py": "hull_generality.json",
    "hull_sweep.py": "hull_sweep.json",
    "export_equivalence.py": "export_equivalence.json",
    "export_timing.py": "export_timing.json",
    "cosim_closed_loop.py": "cosim_closed_loop.json",
}


def _median(values) -> float:
    v = sorted(values)
    return (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2


def _export_equivalence(d):
    # The C controller is the Python one whatever the machine: its roll and fallbacks are goals, not timings.
    assert d["worst_roll_rel_diff"] == max(r["roll_rel_diff"] for r in d["rows"])
    assert d["worst_fallback_diff_per_1200"] == max(r["fallback_diff_per_1200"] for r in d["rows"])
    assert d["goal_met"], d


def _cosim_closed_loop(d):
    # libcosim's loop is rrs run --command-delay 1's, whatever the machine (rhc.studies.cosim, rhc.studies.latency).
    assert d["worst_libcosim_minus_late_points"] == max(abs(r["libcosim_minus_late_points"]) for r in d["rows"])
    assert d["late_goal_met"], d


def _export_timing(d):
    for r in d["rows"]:
        assert r["py_p99_us"] >= r["py_median_us"] > 0 and r["c_p99_us"] >= r["c_median_us"] > 0, r
        assert r["median_ratio"] == r["c_median_us"] / r["py_median_us"]
    assert d["worst_median_ratio"] == max(r["median_ratio"] for r in d["rows"])
    assert d["goal_met"] == (d["worst_median_ratio"] <= 0.8 and d["worst_c_p99_us"] <= 300.0)


def _closed_loop_timing(d):
    assert d["rhc_median_s"] == _median(r["rhc_s"] for r in d["rows"])


def _seaway_timing(d):
    assert d["max_ms"] >= d["median_ms"] > 0 and d["goal_met"] == (d["median_ms"] < 50.0)


def _solver_timing(d):
    for row in d["rows"]:
        for k, v in row.items():
            if k != "N" and isinstance(v, dict):
                assert v["p99_us"] >= v["median_us"] > 0, (row["N"], k)


def _tune_weights(d):
    red = [r["roll_rms_reduction_pct"] for r in d]
    assert red == sorted(red, reverse=True) and all(-100 < x < 100 for x in red)


def _loss_decomposition(d):
    s = d["summary"]["A"]
    assert s["violations"] == 0 and s["bound"]["mean"] > s["shipped"]["mean"]


def _horizon_study(d):
    rhc = [r for r in d["runs"] if r["controller"] == "rhc"]
    assert rhc and all(r["bound_violations"] == 0 for r in rhc)


_comparators = _horizon_study


def _operability_scaling(d):
    assert d["speedup"]["identical"] is True
    assert d["speedup"]["ratio"] == d["speedup"]["one_worker_s"] / d["speedup"]["two_workers_s"]


def _rrs_wall(d):
    assert d["median_s"] == _median(r["rrs_s"] for r in d["rows"])
    assert all(r["rrs_s"] > r["imports_s"] > 0 for r in d["rows"])


def _heading_limit(d):
    for r in d["rows"]:
        # The heading bound can only cost the clairvoyant optimum roll; the least peak is a lower bound on the
        # peak of the exact-preview QP with the limit, which sails the same linearised forecast.
        limited = r["clairvoyant_roll_limited_pct"]
        assert limited is None or limited <= r["clairvoyant_roll_pct"] + 1e-6
        assert all(r[k]["bound_violations"] == 0 for k in ("rhc", "rhc N30", "rhc limited"))
    assert d["failures"] == []


def _sea_change(d):
    assert d["failures"] == [] and all(r[k]["bound_violations"] == 0 for r in d["rows"]
                                       for k in ("never", "reidentifying", "identified on C"))


def _load_models(d):
    for case in d["cases"].values():
        # The per-sea choice sails one of the two models: realisation by realisation its result is one of theirs.
        for i, x in enumerate(case["chosen"]["per_realisation_pct"]):
            assert x in (case["roll-only"]["per_realisation_pct"][i], case["with yaw"]["per_realisation_pct"][i])
        assert all(v["bound_violations"] == 0 for v in case.values())


def _step_latency(d):
    for name, s in d["summary"].items():
        for key in ("wall_s", "cpu_s", "iterations"):
            q = s[key]
            assert q["p50"] <= q["p99"] <= q["p99.9"] <= q["max"], (name, key)
        assert s["iterations"]["max"] <= s["budget"] and s["bound_violations"] == 0, name
        assert s["budget_hit_share"] == s["budget_hits"] / s["steps"]


def _mutation_score(d):
    assert d["tool"].startswith("cosmic-ray ") and len(d["table"]) == len(d["modules"]) == 1
    row = d["table"][0]
    rec = d["modules"][row["module"]]
    keys = rec["sampled_keys"]
    assert row["complete"] and rec["complete"] and rec["tests"] and rec["baseline_seconds"] > 0
    assert len(keys) == len(set(keys)) == row["sampled"] == min(d["sample"], row["generated"]) > 0
    outcomes = [rec["mutants"][k]["outcome"] for k in keys]
    counts = {o: outcomes.count(o) for o in ("killed", "survived", "timeout", "equivalent")}
    assert sum(counts.values()) == len(keys) and all(row[o] == c for o, c in counts.items())
    for k in keys:  # every mutant run is a real edit of its module, timed
        m = rec["mutants"][k]
        assert m["outcome"] == "equivalent" or (m["original"] != m["mutant"] and m["seconds"] > 0), k
    n = len(keys) - counts["equivalent"]
    p = (counts["killed"] + counts["timeout"]) / n
    assert math.isclose(row["score_pct"], 100 * p) and math.isclose(row["stderr_pct"], 100 * math.sqrt(p * (1 - p) / n))
    assert row["survivors"] == [k for k, o in zip(keys, outcomes, strict=True) if o == "survived"]


def _preview_study(d):
    a = d["summary"]["A"]
    rows = a["rows"]
    assert all(r["violations"] == 0 and r["fallbacks"] == 0 for r in rows.values())
    # The clairvoyant optimum knows the loads over the whole window: no horizon of exact preview beats it.
    assert a["bound"] >= rows["exact|40"]["roll_pct"] > rows["none|40"]["roll_pct"]


def _preview_error(d):
    a = d["summary"]["A"]
    assert all(e is not None and e < 1e-9 for e in a["exact"]["normalised_error"])
    assert all(c is None or c > 0.9 for c in a["radar"]["correlation"])
    # A sensor never claims a forecast outside its zone: the blind radar forecasts no lead before its zone's
    # start (counted from the observation time; a forecast is up to latency + update period = 3.5 s old).
    zone = a["radar blind 500 m, 30 s"]["zone_s"]
    leads = d["config"]["leads_s"]
    assert all(c is None for lead, c in zip(leads, a["radar blind 500 m, 30 s"]["correlation"], strict=True)
               if lead < zone[0] - 3.5)


def _preview_timing(d):
    s = d["summary"]
    for solver in ("daqp", "osqp"):
        assert s[f"{solver} radar"]["loop_ratio"] == s[f"{solver} radar"]["loop_wall_s"] / s[f"{solver} none"][
            "loop_wall_s"]
        assert d["goals"][solver]["step_ratio_max"] == max(s[f"{solver} {k}"]["step_cpu_ratio"]
                                                           for k in ("exact", "surrogate", "radar"))


def _hull_constants(d):
    s = d["summary"]
    assert set(s["AR order 2"]) == {"naval A", "container S1"}
    # Clean sensors: the fixed screens reject nothing, and no variant leaves the rudder's bounds.
    assert all(c["violations"] == 0 and c["gated"] == 0 for row in s.values() for c in row.values())


def _hull_generality(d):
    s = d["summary"]
    assert set(s) == {"naval A", "opv A"} and d["failures"] == []
    for cell in s.values():
        assert cell["violations"] == 0
        # No controller within the rudder's bounds beats the clairvoyant bound (its QP's optimum), to 1 point.
        assert max(cell["derived"], cell["fixed"], cell["best_comparator_pct"]) <= cell["bound"] + 1.0
        assert cell["derived_share_pct"] == 100 * cell["derived"] / cell["bound"]
    assert (s["naval A"]["horizon"], s["opv A"]["horizon"]) == (10, 17)


def _hull_sweep(d):
    assert list(d["summary"]) == ["patrol"] and d["failures"] == []
    s = d["summary"]["patrol"]
    assert s["violations"] == 0 and s["worst_cell_pct"] == min(s["cells"].values())


CHECKS = {name: globals()["_" + name[:-3]] for name in QUICK}


@pytest.mark.parametrize("script", sorted(QUICK))
def test_benchmark_quick_mode_runs_and_writes_json(script, tmp_path):
    cmd = [sys.executable, str(ROOT / "benchmarks" / script), "--quick", "--out", str(tmp_path)]
    if script in ("horizon_study.py", "comparators.py"):
        cmd += ["--json", str(tmp_path / QUICK[script])]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    CHECKS[script](json.loads((tmp_path / QUICK[script]).read_text()))


def test_every_benchmark_has_a_quick_mode():
    scripts = {p.name for p in (ROOT / "benchmarks").glob("*.py") if not p.name.startswith("_")}
    tested_elsewhere = {"prediction_error.py", "fault_soak.py", "model_step_timing.py"}
    assert scripts == set(QUICK) | tested_elsewhere
    for name in scripts:
        assert "--quick" in (ROOT / "benchmarks" / name).read_text(), name


def test_loss_decomposition_quick_orders_the_rows(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "loss_decomposition.py"), "--quick", "--out",
                    str(tmp_path)], check=True, capture_output=True)
    s = json.loads((tmp_path / "loss_decomposition.json").read_text())["summary"]["A"]
    assert s["violations"] == 0
    # The bound is a bound, and exact preview over a longer horizon is worth at least as much.
    assert s["bound"]["mean"] >= s["preview N=40"]["mean"] >= s["preview N=10"]["mean"] - 0.5
    assert s["bound"]["mean"] > s["shipped"]["mean"]


def test_mutants_in_annotations_nothing_evaluates_are_not_made(tmp_path):
    """Under ``from __future__ import annotations`` the three annotations of ``f`` (columns counted by hand) are
    strings nothing evaluates: no mutant there, while the ``|`` in the body stays mutable; without the import the
    annotations are evaluated and their mutants stay."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from mutation_score import annotation_spans, mutants
    finally:
        sys.path.pop(0)
    body = "def f(a: int | None, b: float = 1.0) -> int | None:\n    x: int | None = a\n    return a | 1\n"
    source = "from __future__ import annotations\n\n" + body
    assert annotation_spans(source) == [((3, 9), (3, 19)), ((3, 24), (3, 29)), ((3, 40), (3, 50)),
                                        ((4, 7), (4, 17))]
    assert annotation_spans(body) == []
    path = tmp_path / "m.py"
    path.write_text(source)
    lines = {m["line"] for m in mutants(str(path)) if "BitOr" in m["operator"]}
    assert lines == {5}
    path.write_text(body)
    # (cosmic-ray itself makes none in a local variable's annotation, which Python never evaluates)
    assert {m["line"] for m in mutants(str(path)) if "BitOr" in m["operator"]} == {1, 3}
