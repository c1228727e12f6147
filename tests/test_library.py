"""The controller library apart from the study application: lean imports and one controller interface."""

import json
import subprocess
import sys

import numpy as np

from rhc import Controller, RHCController, Telemetry

HEAVY = ("matplotlib", "control", "plant.simulation", "plant.seaway", "plant.wave_loads", "plant.wave_response",
         "plant.scenarios", "rhc.studies", "rhc.comparators")


def test_import_rhc_loads_no_plotting_simulation_or_seaway():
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
    from plant import NavalVessel, Rudder, thesis_rudder_to_roll
    from rhc.autopilot import CourseAutopilot
    from rhc.comparators import DiscreteController, cheap_control, thesis_design

    rhc_ctrl = RHCController(beam_model, *noise)
    ap = CourseAutopilot.design(NavalVessel(), Rudder(), 7.717)
    C, w = thesis_design("cheap", thesis_rudder_to_roll())
    comp = DiscreteController(C, 0.25, w, ap)
    for ctrl in (rhc_ctrl, ap, comp):
        assert isinstance(ctrl, Controller)
        ctrl.reset()
        u = ctrl.step(np.zeros(4), u_prev=0.0)
        assert np.isfinite(u) and isinstance(ctrl.telemetry, Telemetry)
    tel = rhc_ctrl.telemetry
    assert tel.status == "solved" and tel.iterations > 0 and tel.solve_time > 0 and tel.fallback_count == 0
    assert set(tel.fault_counts) >= {"solver_exception", "measurement_gated"}
    assert comp.telemetry.status == "n/a"
    assert cheap_control is not None
