"""What a study writes (rhc.studies.runner): a run's record in display units, one conversion each, and the
summaries' means, deviations and sums."""

import math

import control
import numpy as np
import pytest


def test_a_runs_record_gives_every_angle_in_degrees_and_the_reductions_by_hand():
    """``runner.record`` (the JSON's runs): the SI measures of ``RunMeasures`` in degrees at the edge, one
    conversion each; the reductions ``100 (1 - x / x_open)``."""
    from rhc.studies.experiment import RunMeasures
    from rhc.studies.runner import record

    m = RunMeasures(controller="rhc", roll_rms=0.03, roll_rms_open=0.05, roll_var_reduction_pct=64.0,
                    mii_per_min=1.0, mii_open_per_min=4.0, mii_rice_per_min=0.9, roll_acc_rms=0.07, yaw_rms=0.011,
                    max_abs_heading_deviation=0.13, rudder_rms=0.17, max_abs_rudder=0.19, max_abs_rudder_rate=0.23,
                    fraction_at_angle_limit=0.1, fraction_at_rate_limit=0.2, bound_violations=0, fallbacks=3,
                    faults=0, rro_5deg_pct=12.0)
    r = record(m, 10, 0, "A", "load", 0)
    deg = 180.0 / math.pi
    for key, rad in (("roll_rms_deg", 0.03), ("roll_rms_open_deg", 0.05), ("yaw_rms_deg", 0.011),
                     ("max_abs_heading_deviation_deg", 0.13), ("rudder_rms_deg", 0.17), ("max_abs_rudder_deg", 0.19),
                     ("max_abs_rudder_rate_deg_s", 0.23), ("roll_acc_rms_deg_s2", 0.07)):
        assert r[key] == pytest.approx(rad * deg, rel=1e-9), key
    assert r["roll_rms_reduction_pct"] == pytest.approx(40.0) and r["mii_reduction_pct"] == pytest.approx(75.0)
    assert (r["controller"], r["horizon"], r["disturbance"], r["fallbacks"]) == ("rhc", 10, "load", 3)


def test_summaries_average_every_measure_of_the_records():
    """``summarise``: per controller, the mean and SD of every numeric field after the record's labels
    (``roll_rms_deg`` first) and of the extra fields, and the sums of the counts, by hand on two records."""
    from rhc.studies.runner import EXTRA_FIELDS, RECORD_FIELDS, summarise

    numeric = [f for f in RECORD_FIELDS[4:] + EXTRA_FIELDS if f not in ("bound_violations", "fallbacks", "faults")]
    assert numeric[0] == "roll_rms_deg"
    recs = [{"controller": "rhc", "disturbance": "load", "horizon": 10, "realisation": i,
             **{f: float(j + 2 * i) for j, f in enumerate(numeric)},
             "bound_violations": 0, "fallbacks": 3 + i, "faults": i} for i in range(2)]
    entry = summarise(recs)[("rhc",)]
    assert entry["n"] == 2 and entry["fallbacks"] == 3 + 4 and entry["faults"] == 1
    for j, f in enumerate(numeric):
        assert entry[f] == pytest.approx(j + 1.0), f
        assert entry[f + "_std"] == pytest.approx(1.0), f
    # One record, or one finite value of a field: its mean, and no SD (None, not 0).
    one = summarise(recs[:1])[("rhc",)]
    assert one["n"] == 1 and one["roll_rms_deg"] == 0.0 and one["roll_rms_deg_std"] is None
    recs[1]["yaw_rms_deg"] = None
    entry = summarise(recs)[("rhc",)]
    j = numeric.index("yaw_rms_deg")
    assert entry["yaw_rms_deg"] == float(j) and entry["yaw_rms_deg_std"] is None
    recs[0]["yaw_rms_deg"] = math.nan
    assert summarise(recs)[("rhc",)]["yaw_rms_deg"] is None


def test_a_study_refuses_no_realisation_and_an_unknown_keep_results():
    from rhc.studies.runner import run_study

    with pytest.raises(ValueError, match=r"realisations must be >= 1, got 0"):
        run_study(("A",), ("open",), realisations=0)
    with pytest.raises(ValueError, match=r"keep_results must be 'none', 'first'"):
        run_study(("A",), ("open",), keep_results="some")


# Thesis tables 5.1-6.6 [Macovez2008] as printed: "heading w_e RMS RSR" per wave period, one line per table.
_PRINTED = {
    ("cheap", 6): "Quartering 0.415 12 21 Beam 1.047 65 88 Bow 1.679 26 45 Head 1.941 14 25",
    ("cheap", 8): "Quartering 0.429 18 33 Beam 0.785 66 88 Bow 1.141 63 86 Head 1.288 57 81",
    ("cheap", 10): "Quartering 0.407 10 18 Beam 0.628 57 81 Bow 0.856 68 90 Head 0.950 67 89",
    ("notch", 6): "Quartering 0.415 21 37 Beam 1.047 60 84 Bow 1.679 36 54 Head 1.941 21 38",
    ("notch", 8): "Quartering 0.429 25 44 Beam 0.785 61 84 Bow 1.141 57 82 Head 1.288 53 78",
    ("notch", 10): "Quartering 0.407 19 35 Beam 0.628 56 81 Bow 0.856 62 85 Head 0.950 61 85",
    ("double-notch", 6): "Quartering 0.415 34 56 Beam 1.047 56 81 Bow 1.679 43 68 Head 1.941 33 56",
    ("double-notch", 8): "Quartering 0.429 36 59 Beam 0.785 55 80 Bow 1.141 55 80 Head 1.288 54 79",
    ("double-notch", 10): "Quartering 0.407 32 54 Beam 0.628 52 76 Bow 0.856 55 80 Head 0.950 56 81",
}


def _printed_cells():
    for (design, period), line in _PRINTED.items():
        words = line.split()
        for i in range(0, len(words), 4):
            yield design, period, words[i].lower(), float(words[i + 1]), int(words[i + 2]), int(words[i + 3])


def test_the_thesis_tables_are_as_printed():
    """``THESIS_TABLES`` holds tables 5.1-6.6's (RMS, RSR) per design, period and heading, as printed."""
    from rhc.studies.runner import THESIS_TABLES

    cells = list(_printed_cells())
    assert len(cells) == 36
    for design, period, heading, _, rms, rsr in cells:
        assert THESIS_TABLES[design][(period, heading)] == (rms, rsr), (design, period, heading)
    assert sum(len(t) for t in THESIS_TABLES.values()) == 36


def test_the_thesis_grid_table_is_each_designs_variance_ratio_by_a_frequency_integral():
    """Each cell of ``thesis_grid_table``: the variance reduction ``1 - int |S H|^2 dw / int |H|^2 dw`` with
    ``S = 1 / (1 + C G)`` formed here from the design's and the plant's frequency responses and integrated by
    scipy's ``quad`` (the table uses Lyapunov equations), through eq. 2.13 and through the naval vessel's
    linearisation at 15 kn; the RMS reduction from the same ratio, the narrowband limit ``1 - |S(j w0)|``, the
    printed figures of the cell and its encounter frequency (eq. 3.19) as printed, to 1e-3 rad/s."""
    from scipy.integrate import quad

    from plant import NavalVessel, rudder_to_roll, thesis_rudder_to_roll
    from plant.scenarios import SERVICE_SPEED
    from rhc.comparators import thesis_design
    from rhc.studies.runner import thesis_grid_table

    def response(tf, w):
        num, den = (np.ravel(c) for c in control.tfdata(tf))
        return np.polyval(num, 1j * w) / np.polyval(den, 1j * w)

    G = thesis_rudder_to_roll()
    vessel = NavalVessel()
    hull = rudder_to_roll(vessel, vessel.default_rudder(), SERVICE_SPEED)
    designs = {name: thesis_design(name, G)[0] for name in ("cheap", "notch", "double-notch")}
    rows = {(int(r["period_s"]), r["heading"]): r for r in thesis_grid_table()}
    assert len(rows) == 12
    for design, period, heading, we, rms, rsr in _printed_cells():
        row = rows[(period, heading)]
        # The 10 s quartering sea is printed 0.407 rad/s; eq. 3.19 at 8 m/s gives 0.4007 (the others agree to 1e-3).
        assert row["omega_e"] == pytest.approx(0.4007 if (period, heading) == (10, "quartering") else we, abs=1e-3)
        w0, lam = row["omega_e"], 0.25
        H = control.tf([2 * lam * w0, 0.0], [1.0, 2 * lam * w0, w0 * w0])

        def power(w, plant=None, H=H, C=designs[design]):
            h = response(H, w)
            if plant is not None:
                h = h / (1.0 + response(C, w) * response(plant, w))
            return float(abs(h) ** 2)

        kw = dict(points=[w0], limit=500, epsabs=0.0, epsrel=1e-10)
        off = quad(power, 0.0, 50 * w0, **kw)[0] + quad(power, 50 * w0, np.inf, limit=500)[0]
        ratio = {}
        for key, plant in (("var_pct", G), ("hull_var_pct", hull)):
            on = quad(power, 0.0, 50 * w0, args=(plant,), **kw)[0] + quad(power, 50 * w0, np.inf, args=(plant,),
                                                                         limit=500)[0]
            ratio[key] = on / off
        cell = row[design]
        assert cell["var_pct"] == pytest.approx(100 * (1 - ratio["var_pct"]), abs=1e-6)
        assert cell["hull_var_pct"] == pytest.approx(100 * (1 - ratio["hull_var_pct"]), abs=1e-6)
        assert cell["rms_pct"] == pytest.approx(100 * (1 - math.sqrt(ratio["var_pct"])), abs=1e-6)
        narrow = 100 * (1 - abs(1 / (1 + response(designs[design], w0) * response(G, w0))))
        assert cell["narrowband_rms_pct"] == pytest.approx(narrow, abs=1e-9)
        assert (cell["thesis_rms_pct"], cell["thesis_var_pct"]) == (rms, rsr)


def test_the_slides_figures_and_the_studys_documented_defaults():
    """The slides [DeDona2004] report roll RMS reductions of 55-60 % and MII reductions of 80-90 % for case A
    (over 20 realisations), and N = 10 improving the roll reduction by 10 % over N = 1; ``run_study`` runs
    five realisations of case A with every controller and seed 0 unless told otherwise."""
    import inspect

    from rhc.studies.experiment import CONTROLLERS
    from rhc.studies.runner import SLIDES_CASE_A, run_study

    assert SLIDES_CASE_A == {"roll_rms_reduction_pct": (55.0, 60.0), "mii_reduction_pct": (80.0, 90.0),
                             "n10_over_n1_pct": 10.0}
    p = inspect.signature(run_study).parameters
    assert (p["scenarios"].default, p["controllers"].default) == (("A",), CONTROLLERS)
    assert (p["realisations"].default, p["seed"].default, p["horizons"].default) == (5, 0, None)


def test_a_study_keeps_the_time_series_it_is_told_to_and_the_model_of_realisation_0():
    """``keep_results``: "first" keeps realisation 0's time series only, "all" every realisation's, "none" (the
    default) none; ``models`` holds realisation 0's identified roll spectrum on 300 points of 0.05-3 rad/s,
    the one computed here from a realisation of the same seed."""
    from dataclasses import replace

    from rhc.model import roll_spectrum
    from rhc.studies.experiment import ExperimentConfig, Realisation
    from rhc.studies.runner import run_study

    base = replace(ExperimentConfig(), duration=10.0, identification_time=60.0)
    first = run_study(("A",), ("open", "rhc"), realisations=2, seed=5, workers=1, base=base, keep_results="first")
    assert set(first["results"]) == {("A", 0), ("A", 1)}
    assert first["results"][("A", 0)] and first["results"][("A", 1)] == {}
    every = run_study(("A",), ("open",), realisations=2, seed=5, workers=1, base=base, keep_results="all")
    assert all(every["results"][("A", i)] for i in (0, 1)) and every["models"] == {}
    none = run_study(("A",), ("open",), realisations=2, seed=5, workers=1, base=base)
    assert none["results"] == {("A", 0): {}, ("A", 1): {}}
    real = Realisation(base, 5)
    real.evaluate("rhc")
    omega = np.linspace(0.05, 3.0, 300)
    want = roll_spectrum(real.controller("rhc").model, real.estimator("load").process_noise_covariance(), omega)
    model = first["models"]["A"]
    assert model["disturbance"] == "load"
    np.testing.assert_array_equal(model["omega"], omega)
    np.testing.assert_allclose(model["roll_psd"], want, rtol=1e-12)


def test_the_scenario_bound_is_the_cheap_control_variance_ratio_read_as_an_rms_reduction():
    """``scenario_bound``: ``100 (1 - sqrt(ratio))`` of the variance ratio of thesis eq. 5.8 (an RMS reduction,
    not ``100 (1 - ratio)``), on the named scenario's default configuration and on a scenario given itself."""
    from plant.scenarios import scenario
    from rhc.studies.experiment import ExperimentConfig, cheap_control_bound
    from rhc.studies.runner import scenario_bound

    ratio = cheap_control_bound(ExperimentConfig(scenario=scenario("A")))
    assert 0.0 < ratio < 1.0
    assert scenario_bound("A") == pytest.approx(100.0 * (1.0 - math.sqrt(ratio)), rel=1e-12)
    assert scenario_bound(scenario("A")) == scenario_bound("A")
