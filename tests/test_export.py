"""The exported C controller against the Python one, layer by layer (rhc.export; issue 35).

Four small exports (N = 10: both disturbance models and a tiny iteration budget on OSQP, the 5 deg heading limit
on DAQP) are compiled once each; a closed loop of the Python controller on its own linear model, with sensor
faults, manual overrides and heading references injected, gives the records that the C replays: the QP layer on
the same (q, l, u, warm start), the filter on the same measurements and commands, and the whole step on the same
measurements.
"""

import ctypes
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import AR_BEAM, AW_BEAM

from estimation import AugmentedKalmanFilter, ar_companion
from plant import NavalVessel, Rudder
from plant.units import DEG
from rhc import AugmentedModel, RHCController
from rhc.export import CController, CFilter, build_shared, describe, export_c, find_compiler

STEPS = 400
HOST = Path(__file__).resolve().parent / "data" / "fmu_host.c"
TOLERANCE = 0.002 * DEG  # |delta_C - delta_py| per command (issue 35)


def _model(kind: str) -> AugmentedModel:
    if kind == "slides":
        return AugmentedModel.for_ship(NavalVessel(), Rudder(), 7.717, AW_BEAM)
    return AugmentedModel.for_ship_load(NavalVessel(), Rudder(), 7.717, ar_companion(AR_BEAM))


# (model, iteration budget, heading limit, command delay): the two disturbance models with the default budget (no
# fallback in these records); one with a budget so small that a fifth of the steps fall back (both sides on the
# same steps), which exercises the fallback; the 5 deg heading limit, whose default solver is DAQP; and the step
# that predicts across one period of latency before it plans.
CASES = {"slides": ("slides", None, None, 0), "load": ("load", None, None, 0),
         "slides-budget-60": ("slides", 60, None, 0), "slides-heading-daqp": ("slides", None, 5 * DEG, 0),
         "load-delay-1": ("load", None, None, 1)}
# Largest difference of a QP solution on the same inputs: OSQP's generated code was bit-identical here, DAQP's
# sources (compiled with its reassociating flags) within 1e-11.
QP_TOLERANCE = {"osqp": 1e-12, "daqp": 1e-10}


def _unavailable(reason: str) -> None:
    """Skip for want of a tool, except where ``RRS_REQUIRE_EXPORT=1`` (what ``.ci/run`` sets): a failure there."""
    if os.environ.get("RRS_REQUIRE_EXPORT") == "1":
        pytest.fail(reason)
    pytest.skip(reason)


@pytest.fixture(scope="module", params=list(CASES))
def exported(request, tmp_path_factory, noise):
    if find_compiler() is None:
        _unavailable("no C compiler found (cc, gcc or clang; or CC)")
    kind, budget, heading_limit, delay = CASES[request.param]
    model = _model(kind)

    def build() -> RHCController:
        return RHCController(model, *noise, horizon=10, iteration_budget=budget, heading_limit=heading_limit,
                             command_delay=delay)

    out = tmp_path_factory.mktemp(f"export_{request.param}")
    try:
        desc = export_c(build(), out)
    except RuntimeError as exc:  # the DAQP path's sources: downloaded once (daqp_sources)
        _unavailable(f"DAQP's C sources could not be had: {exc}")
    return build, desc, build_shared(out)


def _inputs(k: int) -> tuple[str, float | None, float | None]:
    """The fault (if any) injected into measurement ``k``, and the step's u_prev and psi_ref arguments."""
    faults = {40: "nan_channel", 41: "nan_channel", 60: "none", 61: "none", 80: "outlier", 100: "huge",
              120: "all_nan", 140: "sign_flip"}
    fault = faults.get(k, "stuck" if 200 <= k < 212 else None)
    u_prev = {150: float("nan"), 160: 1.0, 170: -math.inf, 180: 0.05}.get(k)
    psi_ref = {250: 0.02, 300: 6 * math.pi, 350: 0.0}.get(k)
    return fault, u_prev, psi_ref


def _measure(y: np.ndarray, fault: str | None, stuck: np.ndarray) -> np.ndarray | None:
    y = y.copy()
    if fault == "nan_channel":
        y[1] = np.nan
    elif fault == "none":
        return None
    elif fault == "outlier":
        y[2] = 1e3
    elif fault == "roll_off":
        y[2] += 0.2
    elif fault == "psi_nudge":
        y[3] += 0.018  # 10 model sigmas of the heading's innovation, 4 of a sensor 2.5 times noisier
    elif fault == "huge":
        y[0] = 1.7e308
    elif fault == "all_nan":
        y[:] = np.nan
    elif fault == "sign_flip":
        y = -50 * y
    elif fault == "stuck":
        y[0] = stuck[0] + 0.3
    return y


def _closed_loop(ctrl: RHCController, seed: int = 3, steps: int = STEPS, early: dict | None = None,
                 x0: np.ndarray | None = None):
    """The Python controller on its own linear model with faults (in the first 400 steps; ``early`` maps a
    step to a fault of ``_measure``'s in its place), from the state ``x0`` (default a heading of 0.01 rad):
    measurements, arguments and commands."""
    m = ctrl.model
    rng = np.random.default_rng(seed)
    sd_w = np.sqrt(np.diag(ctrl.process_noise))
    sd_v = np.sqrt(np.diag(ctrl.measurement_noise))
    if x0 is None:
        x = np.zeros(m.n)
        x[m.index("psi")] = 0.01
    else:
        x = x0.copy()
    record = []
    stuck = None
    for k in range(steps):
        y = m.C @ x + rng.normal(size=4) * sd_v
        fault, u_prev, psi_ref = _inputs(k)
        fault = (early or {}).get(k, fault)
        stuck = y if stuck is None or fault != "stuck" else stuck
        meas = _measure(y, fault, stuck)
        u = ctrl.step(meas, u_prev=u_prev, psi_ref=psi_ref)
        record.append((meas, u_prev, psi_ref, u, ctrl.last_used_fallback, ctrl.fault_counts,
                       ctrl.last_heading_slack))
        x = m.A @ x + m.B[:, 0] * u + rng.normal(size=m.n) * sd_w
    return record


def test_the_qp_layer_gives_the_python_solutions_and_iteration_counts(exported):
    build, desc, lib = exported
    ctrl = build()
    calls = []
    solve = ctrl.backend.solve

    def record(q, lower, upper, warm):
        out = solve(q, lower, upper, warm)
        calls.append((q.copy(), lower.copy(), upper.copy(), warm.copy(), np.array(out[0]), out[1], out[3]))
        return out

    ctrl.backend.solve = record
    _closed_loop(ctrl)
    c = CController(lib, desc)
    worst, iterations = 0.0, []
    for q, lower, upper, warm, x_py, solved, it_py in calls:
        x_c, outcome, _, it_c = c.qp_solve(q, lower, upper, warm)
        assert (outcome == "solved") == solved
        iterations.append((it_c, it_py))
        worst = max(worst, float(np.abs(x_c - x_py).max()))
    assert len(calls) == STEPS
    assert all(a == b for a, b in iterations), [i for i, (a, b) in enumerate(iterations) if a != b][:10]
    assert worst <= QP_TOLERANCE[desc.solver]


def test_the_filter_layer_agrees_to_1e_12_with_identical_counters_under_faults(exported):
    """Over 1200 steps (issue 35's filter goal), the faults in the first 400."""
    build, desc, lib = exported
    ctrl = build()
    record = _closed_loop(ctrl, steps=1200)
    kf = ctrl.kalman
    py = AugmentedKalmanFilter(kf.A, kf.B, kf.C, kf.Q, kf.R, limits=kf.limits, initial_state=ctrl.model.initial_state)
    c = CFilter(lib, desc)
    worst = 0.0
    for meas, _, _, u, *_ in record:
        py.update(meas)
        c.update(meas)
        x_py, x_c = py.x, c.x
        worst = max(worst, float(np.linalg.norm(x_c - x_py) / np.linalg.norm(x_py)))
        assert c.rejections == py.rejections
        assert (c.skipped_updates, c.partial_updates) == (py.skipped_updates, py.partial_updates)
        py.predict(u)
        c.predict(u)
    assert worst <= 1e-12
    # The record exercised every screening path: each kind of rejection, a re-initialisation, a skipped and a
    # partial update.
    assert all(v > 0 for v in py.rejections.values()), py.rejections
    assert py.skipped_updates > 0 and py.partial_updates > 0


def test_a_stuck_channel_counts_one_rejection_per_sample_in_c_as_in_python(exported):
    """Roll stuck beyond its limit for 20 samples: 20 out-of-range rejections in both filters (the sample that
    triggers a restart is not counted twice) and the same restarts."""
    build, desc, lib = exported
    ctrl = build()
    kf = ctrl.kalman
    py = AugmentedKalmanFilter(kf.A, kf.B, kf.C, kf.Q, kf.R, limits=kf.limits, initial_state=ctrl.model.initial_state)
    c = CFilter(lib, desc)
    rng = np.random.default_rng(2)
    for k in range(1, 21):
        y = rng.normal(scale=0.2, size=kf.C.shape[0]) * kf.limits
        y[0] = 2.0 * kf.limits[0]
        for f in (py, c):
            f.update(y)
            f.predict(0.0)
        assert c.rejections == py.rejections and py.rejections["out_of_range"] == k
    assert py.rejections["reinitialised"] == 2


def test_the_c_filter_s_gate_opens_on_the_sample_pythons_does(exported):
    """After a reset, a 20-sigma roll outlier as the 8th sample goes in and as the 9th is gated, in C as in
    Python (``REINIT_AFTER`` = 8); the estimates agree."""
    build, desc, lib = exported
    kf = build().kalman
    outlier = np.array([0.0, 0.0, 20.0 * math.sqrt(kf.innovation_covariance[2, 2]), 0.0])
    for k, gated in ((8, 0), (9, 4)):
        py = AugmentedKalmanFilter(kf.A, kf.B, kf.C, kf.Q, kf.R, limits=kf.limits, initial_state=kf._initial_state)
        c = CFilter(lib, desc)
        for f in (py, c):
            for _ in range(k - 1):
                f.update(np.zeros(4))
                f.predict(0.0)
            f.update(outlier)
        assert py.rejections["gated"] == c.rejections["gated"] == gated, k
        np.testing.assert_allclose(c.x, py.x, rtol=1e-12, atol=1e-15)


def _replay(c: CController, record) -> tuple[int, int, int, int]:
    """Step ``c`` on the record's measurements and arguments; compare each command, the fault counts and the
    heading slack with Python's up to the first fallback only one side takes. Returns that step (the record's
    length if none), the bound violations in C over the whole record, and the fallbacks and exceeded heading
    bounds compared."""
    desc = c.desc
    parted, violations, fallbacks, slacks = len(record), 0, 0, 0
    for k, (meas, u_prev, psi_ref, u_py, fb_py, faults_py, slack_py) in enumerate(record):
        held = c.u_prev if u_prev is None or math.isnan(u_prev) else min(max(u_prev, -desc.u_max), desc.u_max)
        u_c = c.step(meas, u_prev=u_prev, psi_ref=psi_ref)
        violations += not (abs(u_c) <= desc.u_max and abs(u_c - held) <= desc.du_max)
        if parted == len(record) and c.last_used_fallback != fb_py:
            parted = k  # a fallback only one side took: the two runs part here
        if k < parted:
            assert abs(u_c - u_py) <= TOLERANCE, f"step {k}: {u_c} against {u_py}"
            assert c.fault_counts == faults_py, f"step {k}"
            assert abs(c.last_heading_slack - slack_py) <= 1e-9, f"step {k}"
            fallbacks += fb_py
            slacks += slack_py > 0
    return parted, violations, fallbacks, slacks


def test_the_whole_step_replayed_agrees_to_0_002_deg_and_never_leaves_the_bounds(exported):
    build, desc, lib = exported
    ctrl = build()
    record = _closed_loop(ctrl)
    parted, violations, fallbacks, slacks = _replay(CController(lib, desc), record)
    assert violations == 0
    # The faults (steps 40-212), the overrides and the heading references (250-350) were all compared.
    assert parted > 360, parted
    # Fallbacks compared: a sixth of the steps with the budget of 60, at most one of 400 with the default budget.
    assert fallbacks > 60 if ctrl.iteration_budget == 60 else fallbacks <= 1, fallbacks
    assert (slacks > 0) == (desc.nh > 0), slacks  # the heading bound was exceeded in the plan, and compared


def _opening(model: AugmentedModel, Q: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An open-loop record to hand over on: 120 steps of the model under a sinusoidal rudder, its sensors 2.5
    times noisier than ``R`` says (the filter's running innovation variance ends above the model's), a dropout
    and an out-of-range roll among them. The measurements, the commands and the state after the record."""
    rng = np.random.default_rng(11)
    x, ys, us = np.zeros(model.n), [], []
    for k in range(120):
        us.append(0.05 * np.sin(0.3 * k))
        ys.append(model.C @ x + 2.5 * rng.normal(size=4) * np.sqrt(np.diag(R)))
        x = model.A @ x + model.B[:, 0] * us[-1] + rng.normal(size=model.n) * np.sqrt(np.diag(Q))
    ys[30][1], ys[60][2] = np.nan, 10.0
    return np.array(ys), np.array(us), x


def test_a_handed_over_controller_steps_as_the_python_one(exported):
    build, desc, lib = exported
    ctrl = build()
    y, u, x_end = _opening(ctrl.model, ctrl.process_noise, ctrl.measurement_noise)
    ctrl.warm_start(y, u)  # the hand-over of rhc.studies.experiment: the filter run over the open loop's record
    c = CController(lib, desc)
    c.hand_over(ctrl)
    assert np.array_equal(c.x, ctrl.kalman.x) and c.u_prev == ctrl.u_prev == u[-1]
    # The warmed filter's gate is open from the first live step, on both sides: a roll 11 deg off is gated; a
    # heading 10 model sigmas off passes the gate of the innovation variance the record measured.
    record = _closed_loop(ctrl, early={0: "roll_off", 2: "psi_nudge"}, x0=x_end)
    assert [r[5]["measurement_gated"] for r in record[:3]] == [4, 4, 4]
    parted, violations, *_ = _replay(c, record)
    assert violations == 0 and parted > 360, parted
    with pytest.raises(ValueError, match="stepped"):
        c.hand_over(ctrl)
    once = build()
    once.step(y[-1])
    with pytest.raises(ValueError, match="hand over a controller that has not stepped since its reset"):
        c.hand_over(once)  # one step is enough to adapt the solver


def test_the_c_warm_start_is_pythons(exported):
    """``CController.warm_start`` (``rrs_warm_start``) over the same open-loop record as
    ``RHCController.warm_start``: the same estimate (to 1e-12), no counts, the same previous command (the
    record's last, here beyond the bound and clipped); then the same commands, the gate open from the first
    step on both sides. An empty record or a non-finite command is refused and changes nothing."""
    build, desc, lib = exported
    ctrl = build()
    y, u, x_end = _opening(ctrl.model, ctrl.process_noise, ctrl.measurement_noise)
    u[-1] = -2 * desc.u_max
    ctrl.warm_start(y, u)
    c = CController(lib, desc)
    c.warm_start(y, u)
    np.testing.assert_allclose(c.x, ctrl.kalman.x, rtol=1e-12, atol=1e-15)
    assert c.u_prev == ctrl.u_prev == -desc.u_max
    assert set(c.fault_counts.values()) == {0} and c.steps == 0
    record = _closed_loop(ctrl, early={0: "roll_off", 2: "psi_nudge"}, x0=x_end)
    assert [r[5]["measurement_gated"] for r in record[:3]] == [4, 4, 4]
    # The estimates differ by rounding here (the hand-over copies them), so a solve at the iteration budget
    # may fall back on one side only and part the runs (step 212 of the load model's record): 200 steps at least.
    parted, violations, *_ = _replay(c, record)
    assert violations == 0 and parted > 200, parted
    before = c.x
    for bad_y, bad_u in ((np.zeros((0, 4)), np.zeros(0)), (y[:3], np.array([0.0, np.nan, 0.0]))):
        with pytest.raises(ValueError, match="a row at least and finite commands"):
            c.warm_start(bad_y, bad_u)
    with pytest.raises(ValueError, match=r"y must be \(n, 4\) and u \(n,\)"):
        c.warm_start(y[:, :3], u)
    np.testing.assert_array_equal(c.x, before)


def test_a_reset_controller_repeats_its_run(exported):
    build, desc, lib = exported
    ctrl = build()
    record = _closed_loop(ctrl)
    c = CController(lib, desc)
    runs = []
    for _ in range(2):
        c.reset()
        runs.append([c.step(meas, u_prev=u_prev, psi_ref=psi_ref) for meas, u_prev, psi_ref, *_ in record])
    assert runs[0] == runs[1]
    # A reset forgets the heading reference too: after a step towards 0.3 rad, the first step after the reset
    # is a new controller's, in C as in Python.
    py, y = build(), np.array([0.01, 0.0, 0.02, 0.0])
    first = build().step(y)
    for target in (py, c):
        target.step(y, u_prev=0.0, psi_ref=0.3)
        target.reset()
    assert py.step(y) == first and abs(c.step(y) - first) <= TOLERANCE


def test_the_c_daqp_step_stops_at_the_iteration_budget_as_pythons(noise, tmp_path):
    """With a heading limit (DAQP) and a budget of one iteration, the C step falls back on the same steps as the
    Python one: DAQP's own iteration limit is replaced by the controller's budget."""
    if find_compiler() is None:
        _unavailable("no C compiler found (cc, gcc or clang; or CC)")

    def build() -> RHCController:
        return RHCController(_model("slides"), *noise, horizon=10, heading_limit=5 * DEG, iteration_budget=1)

    try:
        desc = export_c(build(), tmp_path)
    except RuntimeError as exc:
        _unavailable(f"DAQP's C sources could not be had: {exc}")
    assert desc.solver == "daqp"
    record = _closed_loop(build(), steps=40)
    c = CController(build_shared(tmp_path), desc)
    fallbacks = []
    for meas, u_prev, psi_ref, _, fb_py, *_ in record:
        c.step(meas, u_prev=u_prev, psi_ref=psi_ref)
        fallbacks.append((c.last_used_fallback, fb_py))
    assert sum(py for _, py in fallbacks) >= 10 and all(c_fb == py for c_fb, py in fallbacks)


def test_a_non_finite_heading_reference_is_refused_as_in_python(exported):
    build, desc, lib = exported
    py, c = build(), CController(lib, desc)
    y = np.array([0.01, 0.0, 0.02, 0.0])
    for target in (py, c):
        with pytest.raises(ValueError, match="psi_ref"):
            target.step(y, u_prev=0.05, psi_ref=float("nan"))
    assert c.u_prev == py.u_prev == 0.05 and c.steps == py.steps == 0


def test_the_projection_is_pythons_to_the_bit(exported):
    build, desc, lib = exported
    ctrl, c = build(), CController(lib, desc)
    rng = np.random.default_rng(0)
    du = desc.du_max
    prev = np.concatenate([rng.uniform(-desc.u_max, desc.u_max, 500), [desc.u_max, -desc.u_max, 0.1, 1e-300]])
    for u_prev in prev:
        for u in (u_prev + du, u_prev - du, u_prev + 3 * du, rng.normal(), u_prev + du * (1 + 1e-16)):
            assert c.project(u, u_prev) == ctrl.project(u, u_prev)


def test_the_library_needs_libc_and_libm_only(exported):
    _, _, lib = exported
    if shutil.which("readelf") is None:
        _unavailable("readelf (binutils) is not installed")
    out = subprocess.run(["readelf", "-d", str(lib)], capture_output=True, text=True, check=True).stdout
    needed = {line.split("[")[1].split("]")[0] for line in out.splitlines() if "(NEEDED)" in line}
    assert needed and all(n.startswith(("libc.so", "libm.so")) for n in needed), needed


def test_what_the_c_step_does_not_cover_is_refused(noise):
    model = _model("slides")
    with pytest.raises(ValueError, match="time_budget"):
        describe(RHCController(model, *noise, time_budget=0.01))
    with pytest.raises(ValueError, match="qpsolvers"):
        describe(RHCController(model, *noise, solver="qpsolvers:quadprog"))


def test_the_fmu_validates_and_steps_as_the_python_controller(noise, tmp_path):
    """The FMU (rhc.export.fmu) in fmpy: valid, the Python commands on the same inputs, the period the only
    step, one instance at a time per process (a freed one makes room for the next)."""
    if find_compiler() is None:
        _unavailable("no C compiler found (cc, gcc or clang; or CC)")
    try:
        import fmpy  # noqa: F401
    except ImportError:
        _unavailable("the FMU is built and checked with fmpy (pip install '.[fmu]')")
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.validation import validate_fmu

    from rhc.export.fmu import export_fmu

    def build() -> RHCController:
        return RHCController(_model("load"), *noise, horizon=10)

    y0, u0, x_end = _opening(build().model, *noise)

    def warmed() -> RHCController:
        ctrl = build()
        ctrl.warm_start(y0, u0)
        return ctrl

    # Exported after the hand-over, as rrs export exports: the FMU's filter starts with its gate open.
    path = tmp_path / "rrs.fmu"
    desc = export_fmu(warmed(), path, c_dir=tmp_path / "c")
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    units = {v.name: v.unit or (v.declaredType.unit if v.declaredType else None) for v in md.modelVariables}
    # The hand-over state's elements are named as the structured naming convention counts them, from 1.
    n = build().model.n
    assert [v.name for v in md.modelVariables if v.name.startswith("x_hand_over")] == [
        f"x_hand_over[{i}]" for i in range(1, n + 1)]
    assert units["p"] == "rad/s" and units["phi"] == "rad" and units["rudder_command"] == "rad"
    assert float(md.defaultExperiment.stepSize) == desc.Ts
    # A roll 11 deg off at the first step is gated; a heading 10 model sigmas off at the third passes the gate
    # of the innovation variance the record measured (2.5 times the model's standard deviation).
    record = _closed_loop(warmed(), early={0: "roll_off", 2: "psi_nudge"}, x0=x_end)
    assert [r[5]["measurement_gated"] for r in record[:3]] == [4, 4, 4]

    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="rrs")
    library = Path(fmu.unzipDirectory) / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    # Held open here, the library stays loaded when fmpy closes it, as in a master that keeps it between runs.
    kept = ctypes.CDLL(str(library))
    fmu.instantiate()
    try:
        second = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzipDirectory,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="second")
        with pytest.raises(Exception):  # noqa: B017 - fmpy raises a bare Exception when instantiation fails
            second.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        parted, commands = len(record), []
        for k, (meas, u_prev, psi_ref, u_py, fb_py, faults_py, _) in enumerate(record):
            fmu.setBoolean([vr["measurement_valid"], vr["override"]], [meas is not None, u_prev is not None])
            if meas is not None:
                fmu.setReal([vr[n] for n in ("p", "r", "phi", "psi")], list(meas))
            if u_prev is not None:
                fmu.setReal([vr["u_prev"]], [u_prev])
            if psi_ref is not None:
                fmu.setReal([vr["psi_ref"]], [psi_ref])
            fmu.doStep(currentCommunicationPoint=k * desc.Ts, communicationStepSize=desc.Ts)
            u = fmu.getReal([vr["rudder_command"]])[0]
            commands.append(u)
            if parted == len(record) and bool(fmu.getBoolean([vr["used_fallback"]])[0]) != fb_py:
                parted = k
            if k < parted:
                assert abs(u - u_py) <= TOLERANCE, f"step {k}"
                counts = fmu.getInteger([vr[f"fault_{kind}"] for kind in desc.fault_kinds])
                assert dict(zip(desc.fault_kinds, counts, strict=True)) == faults_py, f"step {k}"
        assert parted > 360, parted
        with pytest.raises(Exception):  # noqa: B017 - fmi2Error of a step other than the period
            fmu.doStep(currentCommunicationPoint=len(record) * desc.Ts, communicationStepSize=0.1)
        # The outputs cannot be set (fmi2Error) and keep their values, and a reference beyond the last real
        # is refused: a master cannot overwrite the command it is about to apply.
        held = (fmu.getReal([vr["rudder_command"]]), fmu.getBoolean([vr["used_fallback"]]),
                fmu.getInteger([vr["fallback_count"]]))
        beyond = 1 + max(v.valueReference for v in md.modelVariables if v.type == "Real")
        for setter, ref, value in ((fmu.setReal, vr["rudder_command"], 0.3), (fmu.setReal, beyond, 0.0),
                                   (fmu.setBoolean, vr["used_fallback"], True),
                                   (fmu.setInteger, vr["fallback_count"], 7)):
            with pytest.raises(Exception):  # noqa: B017 - fmpy raises a bare Exception on fmi2Error
                setter([ref], [value])
        assert (fmu.getReal([vr["rudder_command"]]), fmu.getBoolean([vr["used_fallback"]]),
                fmu.getInteger([vr["fallback_count"]])) == held
    finally:
        fmu.terminate()
        fmu.freeInstance()
    # One instance at a time, not one per load: a freed instance makes room for the next. A hand-over command
    # beyond the rudder's bound, on either side, is taken at the bound: the first output is never outside it.
    for u_hand_over in (-1.0, 1.0):
        again = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzipDirectory,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="again")
        again.instantiate()
        again.setupExperiment(startTime=0.0)
        again.enterInitializationMode()
        again.setReal([vr["u_hand_over"]], [u_hand_over])
        again.exitInitializationMode()
        assert again.getReal([vr["rudder_command"]])[0] == math.copysign(desc.u_max, u_hand_over)
        again.terminate()
        again.freeInstance()
    del kept
    # libcosim (the OSP master) runs the FMU on the same inputs, set by its override manipulator: the same commands.
    assert _libcosim_commands(path, desc.Ts, record, tmp_path) == commands
    # A host without Python (tests/data/fmu_host.c) loads the FMU's library and gives the same commands.
    host = tmp_path / "fmu_host"
    subprocess.run([find_compiler(), "-std=c99", f"-I{tmp_path / 'c'}", str(HOST), "-o", str(host), "-ldl"],
                   check=True, capture_output=True)
    lines = []
    for meas, u_prev, psi_ref, *_ in record:
        y = [0.0] * 4 if meas is None else meas.tolist()
        lines.append(" ".join(map(repr, [int(meas is not None), *y, int(u_prev is not None),
                                         0.0 if u_prev is None else u_prev, int(psi_ref is not None),
                                         0.0 if psi_ref is None else psi_ref])))
    (tmp_path / "inputs.txt").write_text("\n".join(lines) + "\n")
    out = subprocess.run([str(host), str(library), md.guid, repr(desc.Ts), str(tmp_path / "inputs.txt")],
                         capture_output=True, text=True, check=True).stdout
    assert [float(v) for v in out.split()] == commands


LIBCOSIM = Path(__file__).resolve().parent / "data" / "libcosim_run.py"


def _libcosim(*args: str) -> object:
    """``tests/data/libcosim_run.py`` in a process of its own (libcosim's threads stay out of this one, whose
    local Dask workers are forked from it); its JSON output."""
    try:
        import libcosimpy  # noqa: F401
    except ImportError:
        _unavailable("the FMU is run in libcosim with libcosimpy (pip install '.[fmu]')")
    out = subprocess.run([sys.executable, str(LIBCOSIM), *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _libcosim_commands(path: Path, Ts: float, record, tmp: Path) -> list[float]:
    """The controller FMU alone in libcosim, its inputs set before each step by an override manipulator."""
    inputs = [(None if meas is None else meas.tolist(), u_prev, psi_ref) for meas, u_prev, psi_ref, *_ in record]
    (tmp / "libcosim_inputs.json").write_text(json.dumps(inputs))
    return _libcosim("replay", str(path), repr(Ts), str(tmp / "libcosim_inputs.json"))


def test_the_exported_bound_templates_are_the_controllers_after_reset(noise):
    """The description's bound templates (written into the C constants) are the Python controller's bounds as
    ``reset`` leaves them: the box rows at +-u_max, the first rate row at u_prev = 0 (+-du_max)."""
    ctrl = RHCController(_model("load"), *noise, horizon=10)
    desc = describe(ctrl)
    np.testing.assert_array_equal(desc.lower, ctrl._l)
    np.testing.assert_array_equal(desc.upper, ctrl._u)
    assert desc.lower[ctrl._rate_row] == -ctrl.du_max and desc.upper[ctrl._rate_row] == ctrl.du_max
    np.testing.assert_array_equal(desc.upper[:ctrl.N], np.full(ctrl.N, ctrl.u_max))
