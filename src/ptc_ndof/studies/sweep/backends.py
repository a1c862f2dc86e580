"""Where the runs of a sweep execute: the backend registry (serial, joblib processes, Dask,
Ray). Dask and Ray are optional extras, imported only when asked for.

A backend gets the runs in lockstep batches (:func:`~ptc_ndof.studies.sweep.worker.batches`:
runs that share a world) and hands one batch at a time to a worker
(:func:`~ptc_ndof.studies.sweep.worker.run_tasks`), so the workers split batches, not single
runs; every row is yielded as its batch finishes."""

from __future__ import annotations

import os
import re
from collections import deque
from collections.abc import Callable, Generator, Iterator
from typing import Any

from ptc_ndof.errors import MissingDependencyError, UnknownNameError
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.studies.sweep.worker import failed_row, run_task, run_tasks
from ptc_ndof.support.deadline import watch_parent

__all__ = ["BACKENDS", "Backend", "get_backend", "process_pool"]

Backend = Callable[[list[list[Task]], int, Any], Iterator[dict[str, Any]]]
"""``backend(batches, n_jobs, client)`` yields one row per task, in any order."""


def _run_serial(batches: list[list[Task]], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    for batch in batches:
        yield from run_tasks(batch)


def _run_processes(batches: list[list[Task]], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    """joblib's loky pool, one future per batch, at most ``n_jobs`` in flight.

    A dying worker (segfault, ``os._exit``, OOM killer) breaks the pool and fails every
    future in flight; the tasks of those batches are rerun one at a time, so the one that
    kills its worker again is named in a failure row, and the pool is rebuilt for the rest.
    """
    from concurrent.futures.process import BrokenProcessPool

    pending = deque(batches)
    while pending:
        suspects = yield from _pool_pass(pending, n_jobs)
        # alone in the pool: a crash now is this task's
        for task in (t for batch in suspects for t in batch):
            future = process_pool(n_jobs).submit(run_task, task)
            try:
                yield future.result()
            except BrokenProcessPool as exc:
                yield _died(task, exc)
            except Exception as exc:  # unpicklable task or result
                yield failed_row(task, exc)


def _died(task: Task, exc: BaseException) -> dict[str, Any]:
    """The failure row of a task whose worker process died (``exc``: the broken pool)."""
    row = failed_row(task, exc)
    row["error"] = (
        f"the worker process died running this task ({_exit_codes(exc)}): a crash "
        "in native code (segfault), os._exit or the out-of-memory killer; the other "
        "runs went on"
    )
    return row


def _exit_codes(exc: BaseException) -> str:
    found = re.search(r"exit codes of the workers are \{(.*?)\}", str(exc))
    return f"exit code {found.group(1)}" if found else type(exc).__name__


def process_pool(n_jobs: int) -> Any:
    """joblib's reusable loky executor of ``n_jobs`` workers (a new one if the last broke),
    whose workers exit when this process dies
    (:func:`~ptc_ndof.support.deadline.watch_parent`, started as each worker starts)."""
    # joblib's own executor, not a bare loky one: joblib.Parallel (studies) reuses the same
    # process-wide pool and expects its memmapping state ('_temp_folder_manager').
    from joblib.executor import get_memmapping_executor

    return get_memmapping_executor(n_jobs, initializer=watch_parent, initargs=(os.getpid(),))


def _pool_pass(
    pending: deque[list[Task]], n_jobs: int
) -> Generator[dict[str, Any], None, list[list[Task]]]:
    """Run ``pending`` until it is empty or a worker dies; returns the batches then in
    flight."""
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    executor = process_pool(n_jobs)
    flight: dict[Any, list[Task]] = {}
    broken: list[list[Task]] = []
    try:
        while pending or flight:
            while pending and len(flight) < n_jobs and not broken:
                batch = pending.popleft()
                flight[executor.submit(run_tasks, batch)] = batch
            if not flight:
                break
            done, _ = wait(flight, return_when=FIRST_COMPLETED)
            for future in done:
                batch = flight.pop(future)
                try:
                    yield from future.result()
                except BrokenProcessPool:
                    broken.append(batch)
                except Exception as exc:  # unpicklable task or result
                    for task in batch:
                        yield failed_row(task, exc)
    except BaseException:  # Ctrl-C or the caller stopped: leave no worker running
        for future in flight:
            future.cancel()
        executor.shutdown(wait=False, kill_workers=True)
        raise
    return broken


def _import_dask() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise MissingDependencyError(
            'backend "dask" needs dask.distributed: pip install "ptc-ndof[dask]"'
        ) from exc
    return distributed


def _run_dask(batches: list[list[Task]], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    distributed = _import_dask()
    owned: list[Any] = []  # what this call started and must close
    if client is None:
        cluster = distributed.LocalCluster(
            n_workers=n_jobs, threads_per_worker=1, processes=True, dashboard_address=None
        )
        owned.append(cluster)
        client = distributed.Client(cluster)
        owned.insert(0, client)
    elif isinstance(client, str):
        client = distributed.Client(client)
        owned.append(client)
    try:
        futures = client.map(run_tasks, batches, pure=False)
        by_future = dict(zip(futures, batches, strict=True))
        for future in distributed.as_completed(futures):
            try:
                yield from future.result()
            except Exception as exc:  # lost worker, unpicklable result...
                for task in by_future[future]:
                    yield failed_row(task, exc)
    finally:
        for obj in owned:
            obj.close()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise MissingDependencyError(
            'backend "ray" needs ray: pip install "ptc-ndof[ray]"'
        ) from exc
    return ray


def _run_ray(batches: list[list[Task]], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        if isinstance(client, str):
            ray.init(address=client)
        else:
            ray.init(num_cpus=n_jobs, include_dashboard=False)
        started = True
    try:
        remote = ray.remote(num_cpus=1)(run_tasks)
        refs = {remote.remote(batch): batch for batch in batches}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            try:
                yield from ray.get(done[0])
            except Exception as exc:  # worker crash: ray.exceptions.RayError
                for task in refs[done[0]]:
                    yield failed_row(task, exc)
    finally:
        if started:
            ray.shutdown()


_RUNNERS: dict[str, Backend] = {
    "processes": _run_processes,
    "serial": _run_serial,
    "dask": _run_dask,
    "ray": _run_ray,
}
_EXTRAS: dict[str, Callable[[], Any]] = {"dask": _import_dask, "ray": _import_ray}

BACKENDS = tuple(_RUNNERS)
"""Backend names accepted by :func:`ptc_ndof.studies.sweep.sweep`."""


def get_backend(name: str) -> Backend:
    """The runner of backend ``name``, with its optional extra imported (fails before any work).

    Raises:
        UnknownNameError: ``name`` is not one of :data:`BACKENDS`.
        MissingDependencyError: backend "dask" or "ray" without its extra installed.
    """
    if name not in _RUNNERS:
        raise UnknownNameError(f"unknown sweep backend {name!r}; known: {', '.join(BACKENDS)}")
    if name in _EXTRAS:
        _EXTRAS[name]()
    return _RUNNERS[name]
