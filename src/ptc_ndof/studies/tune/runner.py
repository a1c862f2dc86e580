"""Where the trials of one batch run: the sweep backends' names, results in submission order.

"serial" (this process), "processes" (alias "joblib": joblib's loky pool), "dask" (a
``distributed`` client, an address, or a LocalCluster started for the whole tuning) and "ray".
The tuner asks the optimiser for a batch of ``n_jobs`` trials, runs the batch here, and tells
the results back in trial order, so the backend changes the wall time, never the result.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError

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


@contextlib.contextmanager
def executor(backend: str, n_jobs: int, client: Any = None) -> Iterator[Map]:
    """A ``map`` on ``backend`` for the duration of the block (clusters it started are
    closed on exit)."""
    check_backend(backend, client)
    if backend == "serial":
        yield lambda fn, jobs: [fn(job) for job in jobs]
    elif backend in ("processes", "joblib"):
        from joblib import Parallel, delayed

        with Parallel(n_jobs=n_jobs, batch_size=1) as parallel:
            yield lambda fn, jobs: list(parallel(delayed(fn)(job) for job in jobs))
    elif backend == "dask":
        with _dask(n_jobs, client) as dask_client:
            yield lambda fn, jobs: list(dask_client.gather(dask_client.map(fn, jobs, pure=False)))
    else:
        with _ray(n_jobs, client) as ray:

            def ray_map(fn: Callable[[Any], dict], jobs: list[Any]) -> list[dict]:
                remote = ray.remote(num_cpus=1)(fn)
                return list(ray.get([remote.remote(job) for job in jobs]))

            yield ray_map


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
