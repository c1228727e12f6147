"""Every benchmark script runs in its --quick mode and writes its JSON (a refactor cannot silently break one).

The figures they print are not asserted here (timings on a shared machine are noisy); the scripts whose
--quick output carries a claim have their own tests (prediction error, fault soak, step timing).
"""

import json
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
}


@pytest.mark.parametrize("script", sorted(QUICK))
def test_benchmark_quick_mode_runs_and_writes_json(script, tmp_path):
    cmd = [sys.executable, str(ROOT / "benchmarks" / script), "--quick", "--out", str(tmp_path)]
    if script in ("horizon_study.py", "comparators.py"):
        cmd += ["--json", str(tmp_path / QUICK[script])]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = json.loads((tmp_path / QUICK[script]).read_text())
    assert data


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
