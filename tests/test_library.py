"""The controller library apart from the study application: lean imports, one controller interface, and the
labels the C library's wrapper (rhc.export.library) puts on the C step's codes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rhc import Controller, RHCController, Telemetry
from rhc.controller import FAULT_KINDS

HEAVY = ("matplotlib", "control", "plant.hulls.naval", "plant.hulls.container",
         "plant.simulation", "plant.sea",
         "plant.scenarios", "rhc.studies", "rhc.comparators")


def test_import_rhc_loads_no_plotting_simulation_seaway_or_hull():
    code = ("import json, sys; import rhc, estimation; "
            "from rhc import RHCController, AugmentedModel, stage_weights, terminal_weight, condense, constraints; "
            "print(json.dumps(sorted(sys.modules)))")
    mods = json.loads(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                     text=True).stdout)
    loaded = [m for m in mods if any(m == h or m.startswith(h + ".") for h in HEAVY)]
    assert loaded == []


def test_comparators_load_on_first_use():
    code = "import sys, rhc; rhc.cheap_control; print('rhc.comparators' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.strip() == "True"


def test_every_controller_implements_the_interface(beam_model, noise):
    """Each controller runs through the protocol alone, and what it returns is what its law gives: at rest the
    RHC and the roll comparator command nothing; the autopilot's PD gives ``kp psi + kd r`` (by hand)."""
    from plant import NavalVessel, Rudder, thesis_rudder_to_roll
    from rhc.autopilot import CourseAutopilot
    from rhc.comparators import DiscreteController, thesis_design

    rhc_ctrl = RHCController(beam_model, *noise)
    ap = CourseAutopilot.design(NavalVessel(), Rudder(), 7.717)
    C, w = thesis_design("cheap", thesis_rudder_to_roll())
    comp = DiscreteController(C, 0.25, w, ap)
    y = np.array([0.0, 0.002, 0.0, 0.03])
    for ctrl, expected in ((rhc_ctrl, 0.0), (ap, ap.kp * 0.03 + ap.kd * 0.002), (comp, ap.kp * 0.03 + ap.kd * 0.002)):
        assert isinstance(ctrl, Controller)
        ctrl.reset()
        rest = ctrl.step(np.zeros(4), u_prev=0.0)
        assert rest == pytest.approx(0.0, abs=1e-9)
        if ctrl is not rhc_ctrl:
            ctrl.reset()
            assert ctrl.step(y, u_prev=0.0) == pytest.approx(expected, rel=1e-12)
    tel = rhc_ctrl.telemetry
    assert tel.status == "solved" and tel.fallback_count == 0 and not tel.used_fallback
    assert tel.fault_counts == dict.fromkeys(FAULT_KINDS, 0)
    assert comp.telemetry == Telemetry() and comp.telemetry.status == "n/a"


def test_the_measures_are_the_records_statistics_by_hand():
    """On one short realisation, the measures ``rrs`` tabulates, recomputed here from the simulated record: roll
    and rudder RMS (mean removed), the fractions of samples at the angle limit (|delta| >= u_max (1 - 1e-6)) and
    at the rate limit (|d delta / dt| >= rate (1 - 1e-3), the rate in rad/s)."""
    from rhc.studies.experiment import ExperimentConfig, Realisation

    cfg = ExperimentConfig(duration=60.0, identification_time=120.0)
    real = Realisation(cfg, 4)
    res = real.evaluate("rhc")
    m = real.measures("rhc")
    assert m.roll_rms == pytest.approx(np.std(res.state[:, 4]), rel=1e-12)
    assert m.rudder_rms == pytest.approx(np.std(res.delta), rel=1e-12)
    assert m.fraction_at_angle_limit == np.mean(np.abs(res.delta) >= cfg.u_max * (1 - 1e-6))
    at_rate = np.mean(np.abs(res.delta_rate) >= cfg.rate * (1 - 1e-3))
    assert m.fraction_at_rate_limit == at_rate and 0.05 < at_rate < 0.95
    # Against the open loop on the same waves: the RMS and the variance reductions, 100 (1 - on / off) of the
    # RMS and of its square (thesis eq. 4.7), and the RRO at 5 deg, 100 (1 - P_on / P_off) with the Rayleigh
    # peak probability P = exp(-phi*^2 / (2 var)) (eq. 4.8-4.9).
    off = real.evaluate("open")
    var, var_off = np.var(res.state[:, 4]), np.var(off.state[:, 4])
    assert m.roll_rms_open == pytest.approx(np.std(off.state[:, 4]), rel=1e-12)
    assert m.roll_rms_reduction_pct == pytest.approx(100 * (1 - np.sqrt(var / var_off)), rel=1e-9)
    assert m.roll_var_reduction_pct == pytest.approx(100 * (1 - var / var_off), rel=1e-9)
    phi = np.radians(5.0)
    peaks = np.exp(-phi**2 / (2 * var)) / np.exp(-phi**2 / (2 * var_off))
    assert m.rro_5deg_pct == pytest.approx(100 * (1 - peaks), rel=1e-9)
    assert m.yaw_rms == pytest.approx(np.std(res.yaw), rel=1e-12)
    assert m.max_abs_heading_deviation == np.max(np.abs(res.yaw))
    assert m.max_abs_rudder == np.max(np.abs(res.delta))
    assert m.max_abs_rudder_rate == np.max(np.abs(res.delta_rate))
    assert m.roll_acc_rms == pytest.approx(np.std(res.roll_acceleration), rel=1e-12)


def test_the_c_wrappers_labels_are_the_c_headers_codes():
    """``REJECTION_KINDS`` in the order of ``rrs_controller.h``'s ``RRS_REJ_*`` indices (the Python filter's
    names, ``estimation.augmented_kf.REJECTION_KINDS``), and ``QP_OUTCOMES`` keyed by ``rrs_qp.h``'s
    ``RRS_QP_*`` codes, read from the headers themselves."""
    import re
    from pathlib import Path

    from estimation.augmented_kf import REJECTION_KINDS as PYTHON_KINDS
    from rhc.export.library import QP_OUTCOMES, REJECTION_KINDS

    c = Path(__file__).resolve().parents[1] / "rhc" / "export" / "c"
    kinds = dict(re.findall(r"#define RRS_REJ_(\w+) (\d+)", (c / "rrs_controller.h").read_text()))
    assert {int(i): k.lower() for k, i in kinds.items()} == dict(enumerate(REJECTION_KINDS))
    assert REJECTION_KINDS == PYTHON_KINDS
    codes = dict(re.findall(r"#define RRS_QP_(\w+) (\d+)", (c / "rrs_qp.h").read_text()))
    label = {"SOLVED": "solved", "NOT_SOLVED": "not solved", "BUDGET": "budget exceeded", "ERROR": "error"}
    assert set(codes) == set(label)
    assert QP_OUTCOMES == {int(code): label[name] for name, code in codes.items()}
