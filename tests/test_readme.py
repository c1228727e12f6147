"""The README's "Using the controller in a real loop" snippet runs as printed."""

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
