"""The README and the getting-started page: their loop snippet runs as printed, and the README stays short."""

import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("page", ["README.md", "docs/getting_started.md"])
def test_loop_snippet_runs_and_commands_stay_within_bounds(page):
    text = (ROOT / page).read_text()
    section = text.split("## The controller in your own loop", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    exec(compile(code, f"{page}-snippet", "exec"), scope)
    ctrl, config = scope["ctrl"], scope["config"]
    assert ctrl.model.disturbance == "load" and ctrl.steps == 8
    # The controller rrs builds for the hull: its horizon, its weights and its rudder limits.
    assert ctrl.N == config.rhc_horizon and ctrl.weights == config.rhc_weights
    assert (ctrl.u_max, ctrl.du_max) == (config.u_max, config.rate * config.Ts)
    assert abs(scope["delta"]) <= ctrl.u_max and np.isfinite(scope["delta"])


def test_readme_is_short_and_its_commands_are_the_ones_ci_runs():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    ci = (ROOT / ".ci" / "run").read_text()
    assert "pip install . && rrs" in text
    assert 'pip install -e ".[dev]" && pytest -q && ruff check .' in text
    assert "pytest -q" in ci and "ruff check ." in ci and "sphinx-build -W" in ci
    # The two snippets must be the same code.
    snippet = [re.search(r"## The controller in your own loop.*?```python\n(.*?)```", (ROOT / p).read_text(), re.S)
               .group(1) for p in ("README.md", "docs/getting_started.md")]
    assert snippet[0] == snippet[1]
