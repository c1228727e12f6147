"""The README's snippets ("Using the controller in a real loop", "Your own ship") run as printed."""

import re
from pathlib import Path

import numpy as np


def test_real_loop_snippet_runs_and_commands_stay_within_bounds():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("## Using the controller in a real loop", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    exec(compile(code, "README-snippet", "exec"), scope)
    ctrl = scope["ctrl"]
    assert ctrl.model.disturbance == "load" and ctrl.steps == 8
    assert abs(scope["delta"]) <= ctrl.u_max and np.isfinite(scope["delta"])


def test_own_ship_snippet_runs():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("## Your own ship", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    exec(compile(code, "README-own-ship", "exec"), scope)
    assert 28.0 < scope["checks"]["roll_period"] < 30.0
    m = scope["real"].measures("rhc")
    assert m.bound_violations == 0 and m.roll_rms_reduction_pct > 0
