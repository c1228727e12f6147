"""Operability study: seeding, serial == Dask LocalCluster cells, the criteria, and the physics' sanity (its engine:
tests/test_engine.py)."""

import math

import numpy as np
import pytest

from rhc.studies.engine import Engine
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.operability import (
    Criteria,
    cell_seed,
    check_grid,
    check_heading_weights,
    lateral_acceleration,
    run_operability,
    sailing_condition,
)

SHORT = ExperimentConfig(duration=60.0, identification_time=60.0)


def test_cell_seeds_are_distinct_and_reproducible():
    seeds = {cell_seed(0, c, r) for c in range(50) for r in range(3)}
    assert len(seeds) == 150 and cell_seed(0, 7, 2) == cell_seed(0, 7, 2) != cell_seed(1, 7, 2)


def test_bad_conditions_are_refused():
    for args, match in (((0, 90, 2.5, 7.5), "speed"), ((18, 90, 2.5, 7.5), "speed"), ((10, -5, 2.5, 7.5), "heading"),
                        ((10, 190, 2.5, 7.5), "heading"), ((10, 90, 0, 7.5), "hs"), ((10, 90, 2.5, 1), "period")):
        with pytest.raises(ValueError, match=match):
            sailing_condition(*args)
    with pytest.raises(ValueError, match="heading weights"):
        check_heading_weights([1, -1], [0, 90])
    assert check_heading_weights([1, 3], [0, 90]).tolist() == [0.25, 0.75]
    with pytest.raises(ValueError, match="roll_rms_deg"):
        Criteria(roll_rms_deg=0)


def test_a_sailing_condition_takes_the_ends_of_its_documented_ranges_and_refuses_just_beyond():
    """Speed within the hull's range (the naval vessel's 1.5-8.7456 m/s, in kn), heading in [0, 180] deg, hs in
    (0, 20] m and T1 in [2, 30] s, each end as documented; beyond each, the refusal names the range."""
    kn = 1852 / 3600
    lo, hi = 1.5 / kn, 17.0
    for args in ((lo, 0, 20.0, 2.0), (hi, 180, 1e-3, 30.0)):
        cell = sailing_condition(*args)
        assert (cell.speed, cell.sea.heading) == (pytest.approx(args[0] * kn, rel=1e-15), math.radians(args[1]))
        assert (cell.sea.hs, cell.sea.t1) == (args[2], args[3])
    for args, says in (((lo - 0.01, 90, 2.5, 7.5), r"speed range 2.92-17 kn \(1.5-8.74556 m/s\), got 2.90577 kn"),
                       ((hi + 0.01, 90, 2.5, 7.5), "got 17.01 kn"),
                       ((10, 180.01, 2.5, 7.5), r"heading must be in \[0, 180\] deg"),
                       ((10, 90, 20.01, 7.5), r"hs must be a significant wave height in \(0, 20\] m, got 20.01 m"),
                       ((10, 90, 2.5, 1.99), r"period must be a mean wave period T1 in \[2, 30\] s, got 1.99 s"),
                       ((10, 90, 2.5, 30.01), "got 30.01 s")):
        with pytest.raises(ValueError, match=says):
            sailing_condition(*args)


def test_a_sailing_condition_is_the_named_scenario_of_the_same_sea_speed_and_heading():
    """Headings in deg from the stern (0 following, 180 head seas), speeds in kn: 15 kn in the slides' seas at
    90, 45 and 135 deg are their cases A, B and C (beam, quartering, bow), to the bit."""
    from plant.scenarios import scenario

    for name, heading, hs, period in (("A", 90, 2.5, 7.5), ("B", 45, 2.5, 7.5), ("C", 135, 4.0, 9.5)):
        cell, case = sailing_condition(15, heading, hs, period), scenario(name)
        assert (cell.sea, cell.speed) == (case.sea, case.speed), name


def test_lateral_acceleration_of_a_still_heeled_ship_is_g_sin_phi():
    state = np.zeros((3, 6))
    state[:, 4] = np.radians(10.0)
    lateral = lateral_acceleration(state, np.zeros((3, 3)), (-3.38, -5.0))
    assert lateral == pytest.approx(9.81 * np.sin(np.radians(10.0)), rel=1e-3)


def test_lateral_acceleration_is_what_the_deck_point_feels_without_a_persons_height():
    """``g sin phi - a_y`` at ``r = (x, 0, z)`` on a moving ship, ``a_y`` the rigid-body acceleration's
    lateral part ``v' + u r + (w' x r)_y + (w x (w x r))_y`` with ``w = (p, 0, r)`` (numpy's cross products):
    the point's own force, not the tipping ratio's, which adds a person's ``-(h/3) p'``."""
    rng = np.random.default_rng(4)
    state = rng.normal(scale=[1.0, 0.5, 0.2, 0.1, 0.2, 0.3], size=(15, 6))
    state[:, 0] += 8.0
    accel = rng.normal(scale=[0.5, 0.3, 0.1], size=(15, 3))
    point = (-3.38, -5.0)
    lateral = lateral_acceleration(state, accel, point)
    r_vec = np.array([point[0], 0.0, point[1]])
    for k in range(15):
        u, v, p, r, phi = state[k, :5]
        vd, pd, rd = accel[k]
        w, wd = np.array([p, 0.0, r]), np.array([pd, 0.0, rd])
        a_y = vd + u * r + np.cross(wd, r_vec)[1] + np.cross(w, np.cross(w, r_vec))[1]
        assert lateral[k] == pytest.approx(9.81 * np.sin(phi) - a_y, rel=1e-12, abs=1e-12)


def test_a_cells_figures_are_its_realisations_records_in_display_units():
    """One cell, one realisation: its roll and yaw RMS are the SD of the roll and heading records in degrees, and
    its ``lateral_acc_rms_g`` the SD of ``g sin(phi) - (v' + u r + x r' - z p')`` at the deck point in units of g
    (9.81 m/s^2), from the records of the same sailing condition and cell seed sailed again."""
    from dataclasses import replace

    from rhc.studies.experiment import Realisation

    out = run_operability([10], [60], [2.5], 7.5, controllers=("open",), realisations=1, seed=3, base=SHORT)
    (cell,) = out["cells"]
    assert cell["seeds"] == [cell_seed(3, 0, 0)]
    real = Realisation(replace(SHORT, scenario=sailing_condition(10, 60, 2.5, 7.5)), cell["seeds"][0])
    res = real.evaluate("open")
    u, v, p, r, phi, psi = res.state.T
    vd, pd, rd = res.accel.T
    x, z = SHORT.deck_point
    lateral = 9.81 * np.sin(phi) - (vd + u * r + x * rd - z * pd)
    assert cell["lateral_acc_rms_g"] == pytest.approx(np.std(lateral) / 9.81, rel=1e-9)
    assert 0.005 < cell["lateral_acc_rms_g"] < 0.5
    assert cell["roll_rms_deg"] == pytest.approx(math.degrees(np.std(phi)), rel=1e-9)
    assert cell["yaw_rms_deg"] == pytest.approx(math.degrees(np.std(psi)), rel=1e-9)


@pytest.fixture(scope="module")
def polar():
    kw = dict(speeds_kn=[10, 17], headings_deg=[0, 45, 90, 135, 180], hs=[2.5], period=7.5,
              controllers=("open", "rhc"), realisations=1, seed=3, base=SHORT)
    serial = run_operability(**kw)
    with Engine("local", 2) as engine:
        local = run_operability(engine=engine, **kw)
    # A cluster reached by its address (as on several machines): workers started apart from the engine.
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.worker.multiprocessing-method": "fork"}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Engine(cluster.scheduler_address) as engine:
        assert cluster.scheduler_address.startswith("tcp://")
        tcp = run_operability(engine=engine, **kw)
    return serial, local, tcp


def test_serial_local_and_tcp_clusters_give_the_same_cells_to_the_bit(polar):
    """One execution model (single-threaded BLAS in every task): the records are equal as floats, not close."""
    serial, local, tcp = polar
    assert serial["cells"] == local["cells"] == tcp["cells"] and serial["failures"] == []
    assert len(serial["cells"]) == 2 * 5 * 2


def test_head_and_following_seas_roll_least_and_the_rhc_helps_where_it_rolls(polar):
    cells = polar[0]["cells"]
    for speed in (10, 17):
        open_roll = {c["heading_deg"]: c["roll_rms_deg"] for c in cells
                     if c["controller"] == "open" and c["speed_kn"] == speed}
        least = min(open_roll, key=open_roll.get)
        assert least in (0.0, 180.0), (speed, open_roll)
        assert max(open_roll[0.0], open_roll[180.0]) < min(open_roll[h] for h in (45.0, 90.0, 135.0))
    by = {(c["speed_kn"], c["heading_deg"], c["controller"]): c for c in cells}
    steps = SHORT.duration / SHORT.Ts
    rhc = [c for c in cells if c["controller"] == "rhc"]
    # The only fallbacks are steps OSQP's iteration budget stopped: under 1 % of the polar's steps (A and C,
    # 20 x 300 s: 0.5 and 0.6 %), a few in a 240-step cell.
    assert sum(c["fallbacks"] for c in rhc) <= 0.01 * steps * len(rhc)
    for (speed, heading, name), c in by.items():
        if name == "rhc":
            assert c["bound_violations"] == 0 and c["fallbacks"] <= 0.03 * steps
            if by[(speed, heading, "open")]["roll_rms_deg"] > 2.0:
                assert c["roll_rms_deg"] < by[(speed, heading, "open")]["roll_rms_deg"], (speed, heading)


def test_operability_is_the_weighted_share_of_operable_cells(polar):
    out = polar[0]
    for name in ("open", "rhc"):
        ok = [c["operable"] for c in out["cells"] if c["controller"] == name]
        assert out["operability_pct"][name] == pytest.approx(100 * np.mean(ok))
    crit = Criteria()
    for c in out["cells"]:
        assert c["operable"] == (c["roll_rms_deg"] <= 4 and c["lateral_acc_rms_g"] <= 0.1 and c["mii_per_min"] <= 1)
        assert crit.holds(c) == c["operable"]


def test_the_polar_s_default_speeds_follow_the_hull_s_top_speed():
    """60, 70, 88 and 100 % of the top of the hull's speed range, to 0.5 kn: the naval vessel's 8.74556 m/s
    (17 kn) gives 10.2, 11.9, 14.96, 17 -> 10, 12, 15, 17; a 3-10 m/s hull (19.44 kn) gives 11.66, 13.6, 17.1,
    19.44 -> 11.5, 13.5, 17, 19 (the top rounded down, inside the range)."""
    from plant import NavalVessel
    from plant.hulls import LinearHull
    from rhc.studies.operability import default_speeds

    assert default_speeds(NavalVessel()) == [10.0, 12.0, 15.0, 17.0]
    assert default_speeds(LinearHull(speed_range=(3.0, 10.0))) == [11.5, 13.5, 17.0, 19.0]
    # 7.78-9.72 kn: 5.8, 6.8 -> 8 (the range's bottom, rounded up), 8.55 -> 8.5, 9.72 -> 9.5.
    assert default_speeds(LinearHull(speed_range=(4.0, 5.0))) == [8.0, 8.5, 9.5]


def test_a_cells_seed_is_its_seedsequence_child_and_the_criteria_hold_at_their_limits():
    """``cell_seed(seed, cell, realisation)`` is numpy's ``SeedSequence(seed, spawn_key=(cell, realisation))``
    state (so (1, 2) and (2, 1) differ); a cell exactly at 4 deg, 0.1 g and 1 MII a minute is operable (the
    limits are inclusive), one a hair beyond any of them is not."""
    from rhc.studies.operability import Criteria, cell_seed

    want = int(np.random.SeedSequence(7, spawn_key=(1, 2)).generate_state(1, dtype=np.uint64)[0])
    assert cell_seed(7, 1, 2) == want and cell_seed(7, 2, 1) != want
    at = {"roll_rms_deg": 4.0, "lateral_acc_rms_g": 0.1, "mii_per_min": 1.0}
    assert Criteria().holds(at)
    for field in at:
        assert not Criteria().holds({**at, field: at[field] * (1 + 1e-9)})


@pytest.mark.parametrize("call, message", [
    (lambda: check_grid([], [90.0], [2.5], 7.5), r"speeds, headings and hs must each name at least one"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, controllers=("open", "lqg")),
     r"controllers must be a list of"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, realisations=0),
     r"realisations must be a whole number >= 1, got 0"),
    (lambda: run_operability([15.0], [90.0], [2.5], 7.5, realisations=True),
     r"realisations must be a whole number >= 1, got True"),
])
def test_a_polar_refuses_an_empty_grid_an_unknown_controller_and_no_realisation(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("weights, refused", [
    ([-1, 2], True), ([1, float("nan")], True), ([0, 0], True), ([1, 2, 3], True),
    ([0, 1], False), ([2, 6], False), (None, False)])
def test_heading_weights_are_one_non_negative_number_a_heading_with_a_positive_sum(weights, refused):
    """Each refusal alone (a negative weight with a positive sum, a NaN, a zero sum, one too many), and the
    weights normalised to sum 1 where accepted, a zero weight included (None: uniform)."""
    if refused:
        with pytest.raises(ValueError, match=r"heading weights must be 2 non-negative numbers \(one per heading\)"):
            check_heading_weights(weights, [0, 90])
    else:
        want = [0.5, 0.5] if weights is None else np.asarray(weights) / np.sum(weights)
        np.testing.assert_allclose(check_heading_weights(weights, [0, 90]), want, rtol=1e-15)


def test_a_cell_whose_every_task_failed_is_left_out_of_the_weighted_share():
    """A failed task is listed; a cell with no task left is left out of the cells and of the weights' total
    (its heading's weight 3 of 4 here), so operability is over the cells that sailed (the docstring)."""
    from rhc.studies.engine import TaskFailure

    class FailBeamSeas:
        def map(self, fn, tasks, progress=None):
            return [TaskFailure(i, "boom") if t[2] == 90.0 else fn(t) for i, t in enumerate(tasks)]

    out = run_operability([10.0], [0.0, 90.0], [2.5], 7.5, controllers=("open",), realisations=1, seed=3,
                          base=SHORT, heading_weights=[1.0, 3.0], engine=FailBeamSeas())
    assert [f["heading_deg"] for f in out["failures"]] == [90.0] and out["failures"][0]["error"] == "boom"
    (cell,) = out["cells"]
    assert cell["heading_deg"] == 0.0 and cell["operable"]
    assert out["operability_pct"] == {"open": 100.0}
