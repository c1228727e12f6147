"""Operability study and its engine: seeding, serial == Dask LocalCluster, failures, and the physics' sanity."""

import numpy as np
import pytest

from rhc.studies.engine import Engine, TaskFailure, check_scheduler
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.operability import (
    Criteria,
    cell_seed,
    check_heading_weights,
    lateral_acceleration,
    run_operability,
    sailing_condition,
)

SHORT = ExperimentConfig(duration=60.0, identification_time=60.0)


def _fails_on_odd(x):
    if x % 2:
        raise RuntimeError(f"odd {x}")
    return x * x


@pytest.mark.parametrize("scheduler", ["none", "local"])
def test_a_failing_task_is_reported_not_fatal(scheduler):
    with Engine(scheduler, 2) as engine:
        out = engine.map(_fails_on_odd, range(5))
    assert [o for o in out if not isinstance(o, TaskFailure)] == [0, 4, 16]
    failures = [o for o in out if isinstance(o, TaskFailure)]
    assert [f.index for f in failures] == [1, 3] and "RuntimeError: odd 3" in failures[1].error


def test_a_failing_task_on_local_workers_is_reported_once_without_dask_s_log():
    """In a process of its own (the workers write to its stderr): the TaskFailure, and no "Compute Failed"."""
    import subprocess
    import sys

    code = ("from rhc.studies.engine import Engine\n"
            "def f(x):\n    raise ValueError('boom')\n"
            "with Engine('local', workers=1) as e:\n    print(e.map(f, [1])[0].error)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.strip() == "ValueError: boom", run.stderr
    assert "Compute Failed" not in run.stderr, run.stderr


def test_scheduler_forms():
    assert check_scheduler("LOCAL") == "local" and check_scheduler("none") == "none"
    assert check_scheduler("tcp://10.0.0.1:8786") == "tcp://10.0.0.1:8786"
    for bad in ("tcp://host", "tcp://host:0", "http://host:8786", "", "process"):
        with pytest.raises(ValueError, match="scheduler"):
            check_scheduler(bad)
    with pytest.raises(RuntimeError, match="with Engine"):
        Engine("local").map(abs, [1])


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


def test_lateral_acceleration_of_a_still_heeled_ship_is_g_sin_phi():
    state = np.zeros((3, 6))
    state[:, 4] = np.radians(10.0)
    lateral = lateral_acceleration(state, np.zeros((3, 3)), (-3.38, -5.0))
    assert lateral == pytest.approx(9.81 * np.sin(np.radians(10.0)), rel=1e-3)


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


def _blas_threads(_task) -> list[int]:
    from threadpoolctl import threadpool_info

    return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]


def test_every_engine_runs_its_tasks_on_one_blas_thread_whatever_the_caller_set():
    """The caller's BLAS pool is set to 2 threads here (whatever ``OPENBLAS_NUM_THREADS`` says, and the forked
    local workers inherit it), so a task sees 1 only because the engine limits it: serially and on a local
    cluster. Outside ``map`` the caller's 2 stay."""
    from threadpoolctl import threadpool_limits

    from rhc.studies.engine import Engine

    with threadpool_limits(2, user_api="blas"):
        assert set(_blas_threads(None)) == {2}
        for scheduler in ("none", "local"):
            with Engine(scheduler, 1) as engine:
                out = engine.map(_blas_threads, [0, 1])
            assert all(o and set(o) == {1} for o in out), (scheduler, out)
        assert set(_blas_threads(None)) == {2}


@pytest.mark.parametrize("scheduler", ["none", "local"])
def test_progress_counts_the_tasks_done_from_one_to_all(scheduler):
    """``progress(done, total)`` after each task: done runs 1, 2, .., total (never 0), whatever the order."""
    calls = []
    with Engine(scheduler, 2) as engine:
        engine.map(abs, [-1, -2, -3], progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_a_scheduler_port_is_one_of_the_65535():
    """Ports 1..65535: 65535 passes, 0 and 65536 are refused."""
    assert check_scheduler("tcp://10.0.0.1:65535") == "tcp://10.0.0.1:65535"
    for bad in ("tcp://10.0.0.1:65536", "tcp://10.0.0.1:70000", "tls://host:0", "tcp://:8786", "tcp://host:"):
        with pytest.raises(ValueError, match="scheduler"):
            check_scheduler(bad)


def test_an_engine_states_its_kind_and_workers_and_refuses_a_worker_count_that_is_not_one_or_more():
    """The documented defaults: a serial engine is "serial" on 1 worker; a local one "dask.distributed" on one
    worker per core unless told; 0, -1, 1.5 and True workers are refused."""
    import os

    assert (Engine("none").name, Engine("none").n_workers) == ("serial", 1)
    assert Engine("local").name == Engine("tcp://10.0.0.1:8786").name == "dask.distributed"
    assert Engine("local").workers == Engine("local").n_workers == (os.cpu_count() or 1)
    assert Engine("local", workers=3).workers == Engine("local", workers=3).n_workers == 3
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="workers must be a whole number >= 1"):
            Engine("local", workers=bad)


def test_a_cluster_engine_maps_only_once_started_and_counts_at_least_one_worker():
    """``map`` on a local or remote engine outside ``with`` is refused (it never falls back to running here); a
    started engine whose scheduler lists no workers yet counts one."""

    class NoWorkersYet:
        def scheduler_info(self):
            return {"workers": {}}

    for scheduler in ("local", "tcp://10.0.0.1:8786", "tls://10.0.0.1:8786"):
        with pytest.raises(RuntimeError, match="needs the engine started"):
            Engine(scheduler).map(abs, [-1])
    engine = Engine("local", workers=2)
    engine._client = NoWorkersYet()
    assert engine.n_workers == 1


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
