"""The study engine (rhc.studies.engine): serial, Dask LocalCluster and remote schedulers run the same tasks, a
failing task is reported and not fatal, progress counts from one to all, each task on one BLAS thread, and the
scheduler and worker arguments refused where they are wrong."""

import pytest

from rhc.studies.engine import Engine, TaskFailure, check_scheduler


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


def test_a_scheduler_given_as_a_bare_port_is_refused():
    with pytest.raises(ValueError, match=r"scheduler must be 'none', 'local' or tcp://HOST:PORT, got 8786"):
        check_scheduler(8786)
