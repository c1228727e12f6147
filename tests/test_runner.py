"""What a study writes (rhc.studies.runner): a run's record in display units, one conversion each, and the
summaries' means, deviations and sums."""

import math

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


def test_a_study_refuses_no_realisation_and_an_unknown_keep_results():
    from rhc.studies.runner import run_study

    with pytest.raises(ValueError, match=r"realisations must be >= 1, got 0"):
        run_study(("A",), ("open",), realisations=0)
    with pytest.raises(ValueError, match=r"keep_results must be 'none', 'first'"):
        run_study(("A",), ("open",), keep_results="some")
