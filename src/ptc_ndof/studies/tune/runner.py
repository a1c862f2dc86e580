"""Where the trials of one batch run: the sweep backends' names, results in submission order.

"serial" (this process), "processes" (alias "joblib": joblib's loky pool), "dask" (a
``distributed`` client, an address, or a LocalCluster started for the whole tuning) and "ray".
The tuner asks the optimiser for a batch of ``n_jobs`` trials, runs the batch here, and tells
the results back in trial order, so the backend changes the wall time, never the result.

Every trial runs under the per-run wall-clock limit (:mod:`ptc_ndof.support.deadline`), in a
worker that exits when the tuning process dies. A worker that dies (a segfault, ``os._exit``,
the out-of-memory killer) fails its batch's pool: the trials of that batch are run again one
at a time, and the one whose worker dies again comes back as an "error" trial naming the cause.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from ptc_ndof.errors import (
    MissingDependencyError,
    ParameterError,
    TimeLimitError,
    UnknownNameError,
)
from ptc_ndof.support.deadline import time_limit, watch_parent

__all__ = ["BACKENDS", "check_backend", "executor"]

Map = Callable[[Callable[[Any], dict], list[Any]], list[dict]]
"""``map(fn, jobs) -> [fn(job) for job in jobs]``, in job order."""

BACKENDS = ("serial", "processes", "joblib", "dask", "ray")


def check_backend(backend: str, client: Any) -> None:
    """UnknownNameError / ParameterError before any work."""
    if backend not in BACKENDS:
        raise UnknownNameError(f"unknown tuning backend {backend!r}; known: {', '.join(BACKENDS)}")
    if client is not None and backend not in ("dask", "ray"):
        raise ParameterError(f"client is only used by the dask and ray backends, not {backend!r}")


@dataclass(frozen=True)
class Limited:
    """``fn(job)`` under a wall-clock limit, in a worker that watches its parent (picklable).

    A :class:`~ptc_ndof.errors.TimeLimitError` that ``fn`` did not turn into its own row
    becomes an "error" row.
    """

    fn: Callable[[Any], dict]
    seconds: float | None
    parent: int = field(default_factory=os.getpid)

    def __call__(self, job: Any) -> dict:
        watch_parent(self.parent)
        start = time.perf_counter()
        try:
            with time_limit(self.seconds, "the trial"):
                return self.fn(job)
        except TimeLimitError as exc:
            return failed(f"{type(exc).__name__}: {exc}", time.perf_counter() - start)


def failed(error: str, wall_time: float = math.nan) -> dict[str, Any]:
    """The row of a trial that returned no metrics."""
    return {"status": "error", "error": error, "t_end": math.nan, "wall_time": wall_time}


@contextlib.contextmanager
def executor(
    backend: str, n_jobs: int, client: Any = None, seconds: float | None = None
) -> Iterator[Map]:
    """A ``map`` on ``backend`` for the duration of the block (clusters it started are
    closed on exit); each job runs under the wall-clock limit ``seconds``."""
    check_backend(backend, client)
    if backend == "serial":
        yield lambda fn, jobs: [Limited(fn, seconds)(job) for job in jobs]
    elif backend in ("processes", "joblib"):
        yield lambda fn, jobs: _processes(Limited(fn, seconds), jobs, n_jobs)
    elif backend == "dask":
        with _dask(n_jobs, client) as dask_client:
            yield lambda fn, jobs: list(
                dask_client.gather(dask_client.map(Limited(fn, seconds), jobs, pure=False))
            )
    else:
        with _ray(n_jobs, client) as ray:

            def ray_map(fn: Callable[[Any], dict], jobs: list[Any]) -> list[dict]:
                remote = ray.remote(num_cpus=1)(Limited(fn, seconds))
                return list(ray.get([remote.remote(job) for job in jobs]))

            yield ray_map


def _processes(fn: Limited, jobs: list[Any], n_jobs: int) -> list[dict]:
    """``[fn(job) for job in jobs]`` on joblib's loky pool; a dead worker's jobs are run
    again alone, and one that kills its worker again is an "error" row."""
    from concurrent.futures import wait
    from concurrent.futures.process import BrokenProcessPool

    from ptc_ndof.studies.sweep.backends import process_pool

    pool = process_pool(n_jobs)
    futures = [pool.submit(fn, job) for job in jobs]
    try:
        wait(futures)
    except BaseException:  # Ctrl-C: leave no worker running
        for future in futures:
            future.cancel()
        pool.shutdown(wait=False, kill_workers=True)
        raise
    out: list[dict] = []
    for future, job in zip(futures, jobs, strict=True):
        try:
            out.append(future.result())
        except BrokenProcessPool:  # alone in a new pool: a crash now is this job's
            try:
                out.append(process_pool(n_jobs).submit(fn, job).result())
            except BrokenProcessPool as exc:
                out.append(failed(_died(exc)))
        except Exception as exc:  # unpicklable job or result
            out.append(failed(f"worker failed: {type(exc).__name__}: {exc}"[:500]))
    return out


def _died(exc: BaseException) -> str:
    import re

    found = re.search(r"exit codes of the workers are \{(.*?)\}", str(exc))
    code = f"exit code {found.group(1)}" if found else type(exc).__name__
    return (
        f"the worker process died running this trial ({code}): a crash in native code "
        "(segfault), os._exit or the out-of-memory killer; the other trials went on"
    )


@contextlib.contextmanager
def _dask(n_jobs: int, client: Any) -> Iterator[Any]:
    distributed = _extra("distributed", "dask")
    owned: list[Any] = []
    if client is None:
        cluster = distributed.LocalCluster(
            n_workers=n_jobs, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = distributed.Client(cluster)
        owned = [client, cluster]
    elif isinstance(client, str):
        client = distributed.Client(client)
        owned = [client]
    try:
        yield client
    finally:
        for obj in owned:
            obj.close()


@contextlib.contextmanager
def _ray(n_jobs: int, client: Any) -> Iterator[Any]:
    ray = _extra("ray", "ray")
    started = not ray.is_initialized()
    if started:
        if isinstance(client, str):
            ray.init(address=client)
        else:
            ray.init(num_cpus=n_jobs, include_dashboard=False)
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def _extra(module: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f'backend "{extra}" needs {module}: pip install "ptc-ndof[{extra}]"'
        ) from exc
