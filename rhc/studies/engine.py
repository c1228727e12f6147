"""Where a study's independent runs execute: in this process, or on a Dask cluster (``dask.distributed``).

A study is a list of independent tasks (one realisation, or one operability cell and realisation), each a
pure function of its arguments: the seed it carries fixes everything random in it (a ``SeedSequence``
child of the study seed), so the results are the same whatever the engine and the number of workers.

Schedulers (``check_scheduler``):

- ``"none"``: serial, in this process;
- ``"local"``: a ``dask.distributed.LocalCluster`` on this machine, one single-threaded worker process per
  core (or ``workers``), started for the study and closed after it;
- ``"tcp://HOST:PORT"`` (or ``tls://``): the scheduler of a running cluster (``dask scheduler`` on one
  machine, ``dask worker tcp://HOST:PORT`` on each of the others, with this package installed on all).

Every task runs with BLAS and OpenMP limited to one thread (``threadpoolctl``), on every engine: in each Dask
worker, local or remote, and around each task of the serial path. One execution model is what makes the
engines agree to the bit: a multi-threaded BLAS sums in another order, and the closed loop amplifies that
rounding (an operability grid run serially with the default thread count differed from the LocalCluster's
by 2.7e-6 deg of roll RMS). It is also the faster choice: the tasks are many small matrix operations, where
BLAS threads only compete for the cores (two workers with two OpenBLAS threads each took 10.5 s for five
case-A realisations that one thread each did in 5.7 s). Code run outside ``Engine.map`` (a user's own loop)
keeps the process's thread count. The local workers are forked from this process where the platform allows
it, so they start with its modules imported (0.2 s instead of 3 s for spawned workers that import numpy,
scipy, filterpy and python-control again). A task that raises does not stop the study: ``map`` returns a
``TaskFailure`` in its place.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from threadpoolctl import threadpool_limits

from plant.hulls.interface import describe_error


def _single_thread_plugin():
    """A Dask worker plugin that limits the worker's BLAS and OpenMP pools to one thread."""
    from dask.distributed import WorkerPlugin

    class SingleThreadBLAS(WorkerPlugin):
        name = "rudder-rhc-single-thread-blas"

        def setup(self, worker) -> None:
            from threadpoolctl import threadpool_limits  # on the worker, which may be another machine

            threadpool_limits(1)

    return SingleThreadBLAS()


@dataclass
class TaskFailure:
    """A task that raised: its position in the task list and the error (one line, with the file and line of a
    user's hull that raised it: ``plant.hulls.interface.describe_error``)."""

    index: int
    error: str
    traceback: str = ""


def check_scheduler(value: str) -> str:
    """``"none"``, ``"local"`` or a scheduler address ``tcp://HOST:PORT`` / ``tls://HOST:PORT``.

    Raises
    ------
    ValueError
        For anything else (naming the accepted forms).
    """
    if not isinstance(value, str):
        raise ValueError(f"scheduler must be 'none', 'local' or tcp://HOST:PORT, got {value!r}")
    v = value.strip()
    if v.lower() in ("none", "local"):
        return v.lower()
    for scheme in ("tcp://", "tls://"):
        if v.startswith(scheme):
            host, _, port = v[len(scheme):].rpartition(":")
            if host and port.isdigit() and 0 < int(port) < 65536:
                return v
    raise ValueError(f"scheduler must be 'none', 'local' or an address tcp://HOST:PORT, got {value!r}")


class Engine:
    """Runs a study's tasks in process, on local workers or on a Dask cluster; use as a context manager.

    The engines and their seeds are described in the module docstring, shown below.

    Parameters
    ----------
    scheduler : str
        ``"none"``, ``"local"`` (default) or a scheduler address.
    workers : int, optional
        Worker processes of the local cluster (default: one per core); ignored otherwise.
    """

    def __init__(self, scheduler: str = "local", workers: int | None = None) -> None:
        self.scheduler = check_scheduler(scheduler)
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self._client = self._cluster = None

    @property
    def name(self) -> str:
        """``"serial"`` or ``"dask.distributed"`` (recorded in the studies' JSON)."""
        return "serial" if self.scheduler == "none" else "dask.distributed"

    @property
    def n_workers(self) -> int:
        """Workers the tasks run on (1 when serial; the cluster's count once started)."""
        if self._client is None:
            return 1 if self.scheduler == "none" else self.workers
        return len(self._client.scheduler_info().get("workers", {})) or 1

    def __enter__(self) -> Engine:
        if self.scheduler == "none":
            return self
        import dask
        from dask.distributed import Client, LocalCluster

        if self.scheduler == "local":
            method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
            with dask.config.set({"distributed.worker.multiprocessing-method": method}):
                # A task's exception comes back as its TaskFailure, which the caller reports: the workers'
                # own "Compute Failed" log would tell it twice, with Dask's internals first.
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=logging.CRITICAL)
            self._client = Client(self._cluster)
        else:
            self._client = Client(self.scheduler, timeout="10s")
        self._client.register_plugin(_single_thread_plugin())
        return self

    def __exit__(self, *exc) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def map(self, fn: Callable, tasks: Sequence, progress: Callable[[int, int], None] | None = None,
            on_result: Callable[[int, object], None] | None = None) -> list:
        """``[fn(t) for t in tasks]`` on the engine, in task order; a task that raised gives a ``TaskFailure``.

        ``progress(done, total)`` and ``on_result(i, output)`` (output of task ``i``, or its ``TaskFailure``)
        are called in this process as tasks finish, in completion order; the workers go on meanwhile.
        """
        tasks = list(tasks)
        out: list = [None] * len(tasks)
        if self.scheduler == "none":
            for i, task in enumerate(tasks):
                out[i] = _call(fn, task, i)
                if on_result:
                    on_result(i, out[i])
                if progress:
                    progress(i + 1, len(tasks))
            return out
        if self._client is None:
            raise RuntimeError("Engine.map needs the engine started: use `with Engine(...) as engine:`")
        from dask.distributed import as_completed

        futures = self._client.map(fn, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for done, fut in enumerate(as_completed(futures), start=1):
            i = index[fut.key]
            if fut.status == "error":
                exc = fut.exception()
                tb = "".join(traceback.format_tb(fut.traceback())) if fut.traceback() is not None else ""
                out[i] = TaskFailure(i, describe_error(exc, fut.traceback()), tb)
            else:
                out[i] = fut.result()
            if on_result:
                on_result(i, out[i])
            if progress:
                progress(done, len(tasks))
        return out


def _call(fn: Callable, task, index: int):
    try:
        with threadpool_limits(1):
            return fn(task)
    except Exception as exc:  # noqa: BLE001 - a failing task is reported, the study goes on
        return TaskFailure(index, describe_error(exc), traceback.format_exc())
