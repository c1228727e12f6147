"""How many small bugs the test suite catches: cosmic-ray mutants of the package's modules, sampled and scored.

For every module of ``MODULES`` (the one place that lists what is mutated and which test files cover it), the
mutation operators of cosmic-ray (https://github.com/sixty-north/cosmic-ray) enumerate the module's mutants; a
seeded random sample of ``--sample`` of them (all where there are fewer) is run, each one alone, against that
module's covering test files (``pytest -x``, stopping at the first failure) in a scratch copy of the package. A
mutant is *killed* when those tests fail, *timed out* when they run past a time-out (the suite does not finish:
counted as caught), a *survivor* when they pass, and *equivalent* when it is listed in ``EQUIVALENTS``
(``benchmarks/mutation_equivalents.txt``, one reviewed line per mutant with its reason; equivalents are not run
and leave the denominator). Before a module's mutants, its test files must pass on the unmodified copy, else the
module gets no score. The score is ``(killed + timed out) / (sampled - equivalent)``, with the binomial standard
error ``sqrt(p (1 - p) / n)`` of that sampled kill rate (0 when every sampled mutant dies: read it with the
sample size). Results go to ``benchmarks/results/mutation_score.json`` after every mutant; a later run with the
same seed and sample size resumes from it, module by module (a module whose source or test list changed starts
again; one whose test files changed runs its survivors again). ``--quick`` scores ``QUICK_MODULE`` with
``QUICK_SAMPLE`` mutants (what ``tests/test_benchmarks.py`` runs).

Why cosmic-ray and not mutmut (both tried on ``rhc/cost.py`` with ``tests/test_qp.py``, 2 shared cores under a
load of about 3.7, ``nice -n 15``; cosmic-ray 8.9.0, mutmut 3.10.0, both install from PyPI and run here):

- *mutants*: cosmic-ray makes 330 for ``rhc/cost.py`` (operator replacements, numbers +-1, comparisons, ``not``,
  decorators, exceptions, loops), module-level constants and dataclass defaults included; mutmut makes 209, and
  only inside top-level functions and methods: it never mutates a module constant (``HORIZON_PERIODS = 0.45``,
  ``MAX_HORIZON = 200``, ``GATE = 36.0``) nor a dataclass default - the "documented defaults that nothing
  asserts" that issue 33 names as a blind spot. 36 of mutmut's 64 survivors in ``stage_weights`` were of the
  kind ``dtype=float`` -> ``dtype=None`` / ``reshape(n, -1)`` -> ``reshape(n, -2)``, equivalent for float input.
- *speed*: mutmut ran all 209 in 4 min 32 s (0.72 mutants/s, one child): it forks a warm pytest process and runs
  only the tests whose trace reached the mutated function (4-17 of the file's 24). cosmic-ray runs the whole test
  command per mutant in a fresh interpreter: 3-4 s a killed mutant, 7-9 s a survivor (the file takes 4.5 s), so
  about 4-5 times slower per mutant - bounded here by the sample.
- *test selection*: mutmut per function, from its trace; cosmic-ray one test command per session (here: per
  module, from ``MODULES``). mutmut marked 29 mutants (``RHCWeights.__post_init__``) "no tests" from that file.
- *sampling*: neither samples on its own; mutmut runs mutants named on its command line, cosmic-ray exposes
  ``mutate_code(source, operator, occurrence)``, so this script draws the seeded sample and applies each mutant.
- *resume*: mutmut keeps exit codes in ``mutants/*.meta``; cosmic-ray's session database resumes ``exec``; this
  script keeps its own per-mutant results (and resumes from them) so the JSON is the one record.
- *report per module*: mutmut lists mutant / status; ``cr-report`` totals per session (one per module).
- *annotations*: both mutate type annotations; under ``from __future__ import annotations`` nothing evaluates
  them, so those mutants (``float | None`` -> ``float / None``: 44 of the 174 mutants of ``rhc/backends.py``, 6
  survivors in a sample of 40)
  cannot change behaviour. ``annotation_spans`` leaves them out before sampling, in a module with that import
  only; ``generated`` counts the rest.
- *fidelity*: mutmut rewrites every function of a mutated module into a trampoline (its source, ``inspect``
  and pickling to the dask workers of ``rhc.studies.engine`` differ from the real module); cosmic-ray writes
  one plain edit to the file, which is what a bug is.

Chosen: cosmic-ray, for mutating the constants and defaults the issue is about and for plain-file mutants, at
the price of speed (a whole run, ``--sample 40`` over ``MODULES``, is estimated in the results JSON from the
measured per-mutant times).

The old hand-written list of 39 mutations stays as an extra (``--hand``); it does not count toward the score.

Usage: python benchmarks/mutation_score.py [--quick] [--modules M[,M...]] [--sample N] [--seed S] [--fresh]
                                           [--hand] [--out DIR]
"""

import argparse
import hashlib
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "benchmarks", "results")
EQUIVALENTS = os.path.join(ROOT, "benchmarks", "mutation_equivalents.txt")
COPIED = ("plant", "estimation", "rhc", "tests", "benchmarks", "docs/cosim", "pyproject.toml")

# The one place that lists the modules to mutate (paths from the repository root; update them here when modules
# move) and, for each, the test files (tests/<name>.py) that cover it. The maps were found with grep on the test
# files' imports and checked for the modules run so far (rhc/cost.py, rhc/qp.py, rhc/settings.py).
MODULES = {
    "rhc/preview.py": ("test_preview",),
    "rhc/controller.py": ("test_controller", "test_heading", "test_faults", "test_library", "test_preview"),
    "rhc/backends.py": ("test_controller", "test_faults"),
    "rhc/qp.py": ("test_qp", "test_heading", "test_controller", "test_preview"),
    "rhc/cost.py": ("test_cost", "test_qp", "test_library"),
    "rhc/settings.py": ("test_settings",),
    "rhc/model.py": ("test_model", "test_qp", "test_controller", "test_faults", "test_limits", "test_load_filter",
                     "test_preview"),
    "rhc/adaptive.py": ("test_adaptive",),
    "rhc/autopilot.py": ("test_autopilot", "test_comparators", "test_library", "test_simulation"),
    "rhc/comparators.py": ("test_comparators", "test_seakeeping", "test_library"),
    "rhc/studies/limits.py": ("test_limits", "test_own_hull"),
    "rhc/studies/engine.py": ("test_engine", "test_operability", "test_tls"),
    "rhc/studies/latency.py": ("test_latency", "test_export"),
    "rhc/studies/cli/__init__.py": ("test_cli", "test_cli_user_hull"),
    "rhc/studies/cli/options.py": ("test_cli", "test_cli_user_hull", "test_own_hull", "test_settings"),
    "rhc/studies/cli/run.py": ("test_cli", "test_cli_user_hull", "test_settings"),
    "rhc/studies/cli/vessels.py": ("test_cli", "test_cli_user_hull", "test_own_hull"),
    "rhc/studies/record.py": ("test_record", "test_cli"),
    "rhc/studies/oracles.py": ("test_limits",),
    "rhc/studies/experiment.py": ("test_experiment", "test_simulation", "test_record", "test_settings", "test_limits",
                                  "test_faults"),
    "estimation/augmented_kf.py": ("test_estimation", "test_faults"),
    "estimation/forecast.py": ("test_forecast", "test_load_filter", "test_estimation"),
    "estimation/load_filter.py": ("test_load_filter", "test_adaptive", "test_preview"),
    "estimation/shaping_filter.py": ("test_estimation",),
    "plant/hulls/interface.py": ("test_hull_interface", "test_user_hull", "test_own_hull", "test_settings"),
    "plant/hulls/linearize.py": ("test_linearize", "test_vessel", "test_container", "test_comparators", "test_settings",
                                 "test_limits"),
    "plant/hulls/checks.py": ("test_checks", "test_user_hull", "test_own_hull", "test_settings"),
    "plant/hulls/template.py": ("test_settings", "test_own_hull"),
    "plant/hulls/container.py": ("test_container", "test_user_hull"),
    "plant/hulls/naval.py": ("test_naval", "test_vessel", "test_simulation", "test_container", "test_user_hull"),
    "plant/rudder.py": ("test_rudder", "test_vessel", "test_simulation", "test_container"),
    "plant/sea/seaway.py": ("test_seaway", "test_simulation", "test_estimation"),
    "plant/sea/spectra.py": ("test_seaway",),
    "plant/sea/wave_loads.py": ("test_wave_loads", "test_simulation", "test_adaptive", "test_preview"),
    "plant/sensors/wave_radar.py": ("test_wave_radar", "test_preview"),
    "plant/sensors/preview_sensors.py": ("test_preview",),
    "plant/seakeeping.py": ("test_seakeeping", "test_faults", "test_limits"),
    "plant/sensors/motion.py": ("test_faults", "test_estimation"),
    "plant/simulation.py": ("test_simulation", "test_library"),
    "plant/scenarios.py": ("test_scenarios", "test_seakeeping"),
    "plant/units.py": ("test_units", "test_rudder", "test_seaway"),
    "plant/sea/wave_response.py": ("test_wave_response", "test_seaway", "test_estimation"),
    "rhc/studies/operability.py": ("test_operability",),
    "rhc/studies/preview_feed.py": ("test_preview_feed",),
    "rhc/studies/runner.py": ("test_runner", "test_simulation", "test_limits"),
    "plant/sensors/preview.py": ("test_preview",),
}
QUICK_MODULE = "rhc/cost.py"
QUICK_SAMPLE = 3
QUICK_TESTS = ("test_cost",)  # the quick run's test file (its module's own, and the fastest covering it)
SAMPLE = 40
SEED = 33
OUTCOMES = ("killed", "survived", "timeout", "equivalent")

# The old hand-written list (an extra, run with --hand; it does not count toward the score):
# (id, file, original text, mutated text, test files that should catch it)
HAND_MUTATIONS = (
    # plant
    ("mii-threshold", "plant/seakeeping.py", "MII_THRESHOLD = 0.25", "MII_THRESHOLD = 0.2", ["test_seakeeping"]),
    ("mii-dead-time", "plant/seakeeping.py", "if t[i] - last >= dead_time:", "if t[i] - last >= 2 * dead_time:",
     ["test_seakeeping"]),
    ("reduction-inverted", "plant/seakeeping.py", "return 100.0 * (1.0 - on / off)",
     "return 100.0 * (1.0 - off / on)", ["test_seakeeping"]),
    ("rate-violation-slack", "plant/seakeeping.py", "np.sum(np.abs(steps) > du_max)",
     "np.sum(np.abs(steps) > 2 * du_max)", ["test_seakeeping", "test_limits"]),
    ("ittc-exponent", "plant/sea/spectra.py", "(t1**4 * w**5)", "(t1**4 * w**4)", ["test_seaway"]),
    ("pm-shape", "plant/sea/spectra.py", "np.exp(-1.25 * (wp / w) ** 4)", "np.exp(-1.5 * (wp / w) ** 4)",
     ["test_seaway"]),
    ("jonswap-sigmas-swapped", "plant/sea/spectra.py", "np.where(w <= wp, 0.07, 0.09)", "np.where(w <= wp, 0.09, 0.07)",
     ["test_seaway"]),
    ("encounter-sign", "plant/sea/seaway.py", "return w - w**2 * speed * math.cos(heading) / G",
     "return w + w**2 * speed * math.cos(heading) / G", ["test_seaway"]),
    ("wave-variance-half", "plant/sea/seaway.py", "return float(0.5 * np.sum(self.amplitude**2))",
     "return float(np.sum(self.amplitude**2))", ["test_seaway"]),
    ("rudder-ramp-time", "plant/rudder.py", "t_ramp = (ae - knee) / self.max_rate", "t_ramp = ae / self.max_rate",
     ["test_rudder"]),
    ("rudder-no-saturation", "plant/rudder.py", "target = min(max(command, -self.max_angle), self.max_angle)",
     "target = command", ["test_rudder"]),
    ("sensor-covariance-std", "plant/sensors/motion.py", "np.maximum(self.noise_std**2, 1e-12)",
     "np.maximum(self.noise_std, 1e-12)", ["test_faults", "test_estimation"]),
    ("rudder-roll-arm-sign", "plant/hulls/linearize.py", "np.array([1.0, -rudder.roll_arm, -rudder.yaw_arm])",
     "np.array([1.0, rudder.roll_arm, -rudder.yaw_arm])", ["test_vessel"]),
    ("roll-kinematics", "plant/hulls/linearize.py", "    A[3, 1] = 1.0\n", "    A[3, 1] = 0.5\n",
     ["test_linearize", "test_vessel"]),
    # estimation
    ("gate-60-sigma", "estimation/augmented_kf.py", "GATE = 36.0", "GATE = 3600.0", ["test_faults"]),
    ("gate-yardstick-min", "estimation/augmented_kf.py", "self.gate * np.maximum(np.diag(S), self._nu_var)",
     "self.gate * np.minimum(np.diag(S), self._nu_var)", ["test_faults", "test_estimation"]),
    ("range-check-off", "estimation/augmented_kf.py",
     "in_range = finite & (np.abs(np.where(finite, y, 0.0)) <= self.limits)",
     "in_range = finite & (np.abs(np.where(finite, y, 0.0)) <= 10 * self.limits)", ["test_faults"]),
    ("companion-shift", "estimation/load_filter.py", "Ad[1:, :-1] = np.eye(q - 1)", "Ad[1:, 1:] = np.eye(q - 1)",
     ["test_load_filter"]),
    ("shaping-transposed", "estimation/shaping_filter.py", "return self.theta.reshape(2, 2)",
     "return self.theta.reshape(2, 2).T", ["test_estimation"]),
    ("forecast-input-lag", "estimation/forecast.py", "Z = Z @ A.T + u[j:j + m, None] * B[None, :]",
     "Z = Z @ A.T + u[j + 1:j + 1 + m, None] * B[None, :]", ["test_forecast", "test_estimation", "test_load_filter"]),
    # rhc
    ("heading-wrap-fmod", "rhc/controller.py", "d = (d + math.pi) % (2 * math.pi) - math.pi",
     "d = math.fmod(d + math.pi, 2 * math.pi) - math.pi", ["test_heading"]),
    ("projection-no-rate", "rhc/controller.py",
     "lo, hi = max(-self.u_max, u_prev - self.du_max), min(self.u_max, u_prev + self.du_max)",
     "lo, hi = -self.u_max, self.u_max", ["test_controller", "test_faults"]),
    ("fallback-not-shifted", "rhc/controller.py", "shifted = np.concatenate((self._plan[1:], self._plan[-1:]))",
     "shifted = self._plan.copy()", ["test_controller"]),
    ("rate-per-second", "rhc/controller.py", "self.du_max = rate * model.Ts", "self.du_max = rate",
     ["test_controller"]),
    ("heading-floor-min", "rhc/controller.py", "return np.maximum(z, HEADING_FLOOR * self.heading_limit)",
     "return np.minimum(z, HEADING_FLOOR * self.heading_limit)", ["test_heading"]),
    ("budget-not-counted", "rhc/controller.py", "                kind = \"budget_exceeded\"",
     "                kind = \"solver_not_solved\"", ["test_controller"]),
    ("difference-matrix", "rhc/qp.py", "return np.eye(N) - np.eye(N, k=-1)", "return np.eye(N) - np.eye(N, k=1)",
     ["test_qp"]),
    ("terminal-weight-dropped", "rhc/qp.py", "Qblk[(N - 1) * n:, (N - 1) * n:] = P",
     "Qblk[(N - 1) * n:, (N - 1) * n:] = Qbar", ["test_qp"]),
    ("cross-term-half", "rhc/qp.py", "H2 = Tblk @ Gammabar + Gammabar.T @ Tblk.T", "H2 = Tblk @ Gammabar",
     ["test_qp"]),
    ("rate-row-sign", "rhc/qp.py", "    upper[N] += u_prev\n", "    upper[N] -= u_prev\n", ["test_qp"]),
    ("stage-cross-term", "rhc/cost.py", "Tbar = B.T @ CSC @ AI", "Tbar = B.T @ CSC @ A", ["test_cost", "test_qp"]),
    ("input-weight-plain", "rhc/cost.py", "Rbar = B.T @ CSC @ B + R", "Rbar = R", ["test_cost", "test_qp"]),
    ("dare-no-cross-term", "rhc/cost.py", ", s=np.asarray(Tbar, float).T)", ")", ["test_cost", "test_qp"]),
    ("zoh-euler-input", "rhc/model.py", "    return E[:n, :n], E[:n, n:]\n", "    return E[:n, :n], B * Ts\n",
     ["test_qp", "test_controller"]),
    ("comparator-roll-rate", "rhc/comparators.py", "u = self.roll_command(y[2])", "u = self.roll_command(y[0])",
     ["test_comparators"]),
    ("prewarp-hz", "rhc/comparators.py", "prewarp_frequency=prewarp)", "prewarp_frequency=prewarp / (2 * math.pi))",
     ["test_comparators"]),
    ("comparator-sign", "rhc/comparators.py", "        return -out\n", "        return out\n", ["test_comparators"]),
    ("autopilot-damping-sign", "rhc/autopilot.py", "return self.kp * e + self.kd * r",
     "return self.kp * e - self.kd * r", ["test_library", "test_comparators"]),
    ("autopilot-time-constant", "rhc/autopilot.py", "T = 1.0 / float(np.min(np.abs(slow)))",
     "T = 1.0 / float(np.max(np.abs(slow)))", ["test_autopilot", "test_library", "test_comparators"]),
)


def cosmic_ray_version() -> str:
    from importlib.metadata import version
    return f"cosmic-ray {version('cosmic-ray')}"


def mutants(path: str) -> list[dict]:
    """Every cosmic-ray mutant of the file at ``path``: its operator and occurrence (what cosmic-ray applies), its
    line, and a key ``Operator line:col[/k]`` (``k`` counts mutants of one operator at one place, e.g. a number
    +1 and -1) that names it in the results and in the equivalents file. Operators that need arguments are left
    out, as in cosmic-ray's default session."""
    from pathlib import Path

    import cosmic_ray.plugins
    from cosmic_ray.ast import ast_nodes, get_ast_from_path

    tree = get_ast_from_path(Path(path))
    spans = annotation_spans(Path(path).read_text())
    out = []
    for name in sorted(cosmic_ray.plugins.operator_names()):
        cls = cosmic_ray.plugins.get_operator(name)
        if cls.arguments():
            continue
        operator = cls()
        seen: dict[str, int] = {}
        positions = [start for node in ast_nodes(tree) for start, _ in operator.mutation_positions(node)]
        for occurrence, (line, col) in enumerate(positions):
            if any(a <= (line, col) < b for a, b in spans):
                continue
            base = f"{name.removeprefix('core/')} {line}:{col}"
            k = seen.get(base, 0)
            seen[base] = k + 1
            out.append({"key": base if k == 0 else f"{base}/{k}", "operator": name, "occurrence": occurrence,
                        "line": line})
    return out


def annotation_spans(source: str) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """``[((line, col), (end_line, end_col)), ...]``: the type annotations of a module that begins with ``from
    __future__ import annotations`` (none otherwise). Such annotations are strings that nothing evaluates, so a
    mutant inside one (``float | None`` -> ``float / None``) cannot change behaviour; ``mutants`` does not make
    them. Without the import an annotation is evaluated and its mutants stay."""
    import ast

    tree = ast.parse(source)
    future = any(isinstance(n, ast.ImportFrom) and n.module == "__future__" and
                 any(a.name == "annotations" for a in n.names) for n in tree.body)
    if not future:
        return []
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args
            every = [*args.posonlyargs, *args.args, *args.kwonlyargs, args.vararg, args.kwarg]
            found += [a.annotation for a in every if a is not None and a.annotation is not None]
            if node.returns is not None:
                found.append(node.returns)
        elif isinstance(node, ast.AnnAssign):
            found.append(node.annotation)
    return [((a.lineno, a.col_offset), (a.end_lineno, a.end_col_offset)) for a in found]


def mutate(source: str, mutant: dict) -> str | None:
    """The source with ``mutant`` applied by cosmic-ray (``None`` when cosmic-ray finds nothing to mutate)."""
    import cosmic_ray.plugins
    from cosmic_ray.mutating import mutate_code

    return mutate_code(source, cosmic_ray.plugins.get_operator(mutant["operator"])(), mutant["occurrence"])


def changed_lines(source: str, mutated: str) -> tuple[str, str]:
    """``(original, mutated)``: the lines the mutant changes, stripped (for the record and the reviewer)."""
    a, b = source.splitlines(), mutated.splitlines()
    i = 0
    while i < min(len(a), len(b)) and a[i] == b[i]:
        i += 1
    j = 0
    while j < min(len(a), len(b)) - i and a[-1 - j] == b[-1 - j]:
        j += 1
    return " / ".join(s.strip() for s in a[i:len(a) - j]), " / ".join(s.strip() for s in b[i:len(b) - j])


def read_equivalents(path: str = EQUIVALENTS) -> dict[tuple[str, str], str]:
    """``{(module, key): reason}`` from the reviewed file: one mutant a line, ``module key | reason``; ``#``
    starts a comment. A key must name one mutant exactly (no patterns) and every line needs a reason."""
    found = {}
    if not os.path.exists(path):
        return found
    with open(path) as fh:
        for number, raw in enumerate(fh, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            head, sep, reason = line.partition("|")
            parts = head.split(None, 1)
            if not sep or not reason.strip() or len(parts) != 2 or any(c in head for c in "*?["):
                raise SystemExit(f"{path}:{number}: want 'module Operator line:col[/k] | reason', got {raw!r}")
            found[(parts[0], parts[1].strip())] = reason.strip()
    return found


def run_tests(folder: str, tests, timeout: float | None = None) -> tuple[str, float]:
    """``(outcome, seconds)`` of ``pytest -x`` on ``tests`` in ``folder`` (its own copy of the package first on
    the path): ``"passed"``, ``"failed"`` or ``"timeout"`` (the whole process group is killed)."""
    env = dict(os.environ, PYTHONPATH=folder, PYTHONDONTWRITEBYTECODE="1")
    shutil.rmtree(os.path.join(folder, ".hypothesis"), ignore_errors=True)  # no example replayed from a mutant
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-W", "ignore",
           *[os.path.join("tests", f"{t}.py") for t in tests]]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        code = proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        return "timeout", time.perf_counter() - t0
    return ("passed" if code == 0 else "failed"), time.perf_counter() - t0


def summarise(module: str, rec: dict) -> dict:
    """The table row of one module's record: counts, score and its binomial standard error."""
    outcomes = [rec["mutants"][k]["outcome"] for k in rec["sampled_keys"] if k in rec["mutants"]]
    counts = {o: outcomes.count(o) for o in OUTCOMES}
    n = len(outcomes) - counts["equivalent"]
    p = (counts["killed"] + counts["timeout"]) / n if n else float("nan")
    se = math.sqrt(p * (1 - p) / n) if n else float("nan")
    return {"module": module, "generated": rec["generated"], "sampled": rec["sampled"], "run": len(outcomes),
            **counts, "score_pct": 100 * p, "stderr_pct": 100 * se, "complete": rec["complete"],
            "survivors": [k for k in rec["sampled_keys"] if rec["mutants"].get(k, {}).get("outcome") == "survived"]}


def score_module(scratch: str, module: str, tests, sample: int, seed: int, equivalents: dict, old: dict | None,
                 save) -> dict:
    """Run (or resume from ``old``) the seeded sample of ``module``'s mutants against ``tests``; ``save(rec)``
    after every mutant."""
    path = os.path.join(scratch, module)
    with open(path) as fh:
        source = fh.read()
    sha = hashlib.sha256(source.encode()).hexdigest()
    every = mutants(path)
    chosen = sorted(random.Random(f"{seed}:{module}").sample(range(len(every)), min(sample, len(every))))
    tests_sha = hashlib.sha256(b"".join(open(os.path.join(scratch, "tests", f"{t}.py"), "rb").read()
                                        for t in ("conftest", *tests))).hexdigest()
    same = (old is not None and old.get("source_sha256") == sha and old.get("tests") == list(tests)
            and old.get("seed") == seed and old.get("sample_size") == sample)
    if same and old.get("tests_sha256") != tests_sha:
        # The tests changed, the module did not: a killed mutant stays killed by a test added, survivors run again.
        old = {**old, "baseline_seconds": None, "complete": False,
               "mutants": {k: v for k, v in old["mutants"].items() if v["outcome"] in ("killed", "timeout")}}
    rec = {"source_sha256": sha, "tests_sha256": tests_sha, "tests": list(tests), "seed": seed,
           "sample_size": sample,
           "generated": len(every), "sampled": len(chosen), "sampled_keys": [every[i]["key"] for i in chosen],
           "baseline_seconds": old.get("baseline_seconds") if same else None,
           "timeout_seconds": old.get("timeout_seconds") if same else None,
           "mutants": dict(old["mutants"]) if same else {}, "complete": False}
    keys = {m["key"] for m in every}
    rec["stale_equivalents"] = sorted(k for (m, k) in equivalents if m == module and k not in keys)
    todo = []
    for i in chosen:
        m, key = every[i], every[i]["key"]
        if (module, key) in equivalents:
            entry = rec["mutants"].get(key, {})
            rec["mutants"][key] = {**entry, "outcome": "equivalent", "reason": equivalents[(module, key)]}
        elif rec["mutants"].get(key, {}).get("outcome") in (None, "equivalent"):
            rec["mutants"].pop(key, None)
            todo.append(m)
    if todo and rec["baseline_seconds"] is None:
        outcome, baseline = run_tests(scratch, tests)
        if outcome != "passed":
            print(f"{module}: the unmodified copy fails {', '.join(tests)}: no score", file=sys.stderr, flush=True)
            rec["baseline_failed"] = True
            return rec
        rec["baseline_seconds"], rec["timeout_seconds"] = baseline, max(60.0, 3 * baseline)
        print(f"{module}: {len(every)} mutants, {len(chosen)} sampled, {len(todo)} to run; unmutated "
              f"{', '.join(tests)} pass in {baseline:.1f} s", flush=True)
    for m in todo:
        mutated = mutate(source, m)
        if mutated is None or mutated == source:
            rec["mutants"][m["key"]] = {"outcome": "unapplied", "line": m["line"]}
            continue
        before, after = changed_lines(source, mutated)
        with open(path, "w") as fh:
            fh.write(mutated)
        try:
            outcome, seconds = run_tests(scratch, tests, timeout=rec["timeout_seconds"])
        finally:
            with open(path, "w") as fh:
                fh.write(source)
        outcome = {"passed": "survived", "failed": "killed"}.get(outcome, outcome)
        rec["mutants"][m["key"]] = {"outcome": outcome, "seconds": round(seconds, 2), "line": m["line"],
                                    "original": before, "mutant": after}
        print(f"  {outcome:8} {m['key']:40} {seconds:5.1f} s  {before[:60]!r} -> {after[:60]!r}", flush=True)
        save(rec)
    rec["complete"] = all(k in rec["mutants"] for k in rec["sampled_keys"])
    save(rec)
    return rec


def print_table(rows: list[dict]) -> None:
    head = ("module", "generated", "sampled", "killed", "survived", "timed out", "equivalent", "score %", "+- %")
    print(f"{head[0]:30} " + " ".join(f"{h:>10}" for h in head[1:]))
    for r in rows:
        cells = (r["generated"], r["sampled"], r["killed"], r["survived"], r["timeout"], r["equivalent"])
        mark = "" if r["complete"] else f"  (partial: {r['run']} of {r['sampled']})"
        print(f"{r['module']:30} " + " ".join(f"{c:>10}" for c in cells)
              + f" {r['score_pct']:>10.1f} {r['stderr_pct']:>10.1f}{mark}")


def copy_package(scratch: str) -> None:
    for name in COPIED:
        src = os.path.join(ROOT, name)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(scratch, name), ignore=shutil.ignore_patterns("__pycache__", "results"))
        else:
            shutil.copy(src, scratch)


def run_hand(out: str) -> int:
    """The old hand-written list (an extra that does not count toward the score)."""
    t0 = time.perf_counter()
    rows, unapplied = [], []
    with tempfile.TemporaryDirectory(prefix="mutation-") as scratch:
        copy_package(scratch)
        suites = sorted({t for m in HAND_MUTATIONS for t in m[4]})
        outcome, baseline = run_tests(scratch, suites)
        if outcome != "passed":
            print(f"the unmodified copy fails {', '.join(suites)}: no score", file=sys.stderr)
            return 1
        for ident, path, old, new, tests in HAND_MUTATIONS:
            target = os.path.join(scratch, path)
            with open(target) as fh:
                source = fh.read()
            if source.count(old) != 1:
                unapplied.append({"id": ident, "file": path, "occurrences": source.count(old)})
                continue
            with open(target, "w") as fh:
                fh.write(source.replace(old, new))
            try:
                outcome, seconds = run_tests(scratch, tests, timeout=max(120.0, 2 * baseline))
            finally:
                with open(target, "w") as fh:
                    fh.write(source)
            rows.append({"id": ident, "file": path, "tests": tests, "outcome": outcome,
                         "killed": outcome != "passed", "seconds": seconds})
            print(f"{'killed  ' if outcome != 'passed' else 'SURVIVED'} {ident:26} {path:30} ({outcome}, "
                  f"{seconds:.0f} s)", flush=True)
    killed = sum(r["killed"] for r in rows)
    print(f"hand list (not the score): {killed} / {len(rows)} killed, {time.perf_counter() - t0:.0f} s; survivors: "
          f"{', '.join(r['id'] for r in rows if not r['killed']) or 'none'}")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "mutation_score_hand.json"), "w") as fh:
        json.dump({"mutations": len(rows), "killed": killed, "unapplied": unapplied, "rows": rows}, fh, indent=1)
    return 0 if not unapplied else 1


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="mutation_score.py", description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true",
                   help=f"{QUICK_MODULE} with {QUICK_SAMPLE} mutants against {', '.join(QUICK_TESTS)} "
                        "(what the test runs; JSON mutation_score_quick.json)")
    p.add_argument("--modules", default=None, help="comma-separated modules of MODULES (default: all)")
    p.add_argument("--sample", type=int, default=SAMPLE, help=f"mutants per module (default {SAMPLE})")
    p.add_argument("--seed", type=int, default=SEED, help=f"sampling seed (default {SEED})")
    p.add_argument("--fresh", action="store_true", help="ignore the results file (no resume)")
    p.add_argument("--count", action="store_true", help="only count each module's mutants")
    p.add_argument("--hand", action="store_true", help="run the old hand-written list instead (not the score)")
    p.add_argument("--out", default=RESULTS, help="folder for the JSON (default benchmarks/results)")
    args = p.parse_args(argv)
    if args.hand:
        return run_hand(args.out)
    modules = {QUICK_MODULE: QUICK_TESTS} if args.quick else dict(MODULES)
    if args.modules and not args.quick:
        wanted = [m.strip() for m in args.modules.split(",")]
        unknown = [m for m in wanted if m not in MODULES]
        if unknown:
            p.error(f"not in MODULES: {', '.join(unknown)}")
        modules = {m: MODULES[m] for m in wanted}
    sample = QUICK_SAMPLE if args.quick else args.sample
    if args.count:
        for m in modules:
            print(f"{m:30} {len(mutants(os.path.join(ROOT, m))):6} mutants")
        return 0
    equivalents = read_equivalents()
    os.makedirs(args.out, exist_ok=True)
    out = os.path.join(args.out, "mutation_score_quick.json" if args.quick else "mutation_score.json")
    data = {}
    if os.path.exists(out) and not args.fresh:
        with open(out) as fh:
            data = json.load(fh)
    data.setdefault("modules", {})
    data.update(tool=cosmic_ray_version(), seed=args.seed, sample=sample)
    t0 = time.perf_counter()

    def save(module, rec):
        data["modules"][module] = rec
        data["table"] = [summarise(m, r) for m, r in data["modules"].items() if "sampled_keys" in r]
        with open(out + ".tmp", "w") as fh:
            json.dump(data, fh, indent=1)
        os.replace(out + ".tmp", out)

    with tempfile.TemporaryDirectory(prefix="mutation-") as scratch:
        copy_package(scratch)
        for module, tests in modules.items():
            old = data["modules"].get(module)
            rec = score_module(scratch, module, tests, sample, args.seed, equivalents, old,
                               lambda r, module=module: save(module, r))
            save(module, rec)
    wall = time.perf_counter() - t0
    rows = [summarise(m, data["modules"][m]) for m in modules]
    data["last_run"] = {"command": " ".join(["python", "benchmarks/mutation_score.py", *(argv or sys.argv[1:])]),
                        "modules": list(modules), "wall_seconds": wall}
    save(next(iter(modules)), data["modules"][next(iter(modules))])
    print_table(rows)
    for r in rows:
        if r["survivors"]:
            print(f"survivors in {r['module']}: {', '.join(r['survivors'])}")
    stale = [(m, k) for m in modules for k in data["modules"][m].get("stale_equivalents", [])]
    if stale:
        print("equivalents that name no mutant (update the file): " + ", ".join(f"{m} {k}" for m, k in stale))
    print(f"wall time {wall:.0f} s; JSON in {out}")
    bad = [m for m in modules if data["modules"][m].get("baseline_failed")
           or any(v["outcome"] == "unapplied" for v in data["modules"][m]["mutants"].values())]
    return 1 if bad or stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
