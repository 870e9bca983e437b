"""Run a sweep on :mod:`dask.distributed`, writing each point as it finishes; resumable.

One task per missing point is submitted to a ``distributed.Client``: a local
cluster on loopback (processes, one thread each) by default, or an existing
scheduler by address (``--scheduler``; one that does not answer within
``scheduler_timeout`` seconds, 10 by default, is an InputError naming the address,
raised before the store is touched).

Nothing listens but dask's own comm ports unless ``dashboard=True``
(``--dashboard``): dask starts an HTTP server on the scheduler (port 8787: the
dashboard, ``/health``, ``/metrics``) and on every worker even with
``dashboard_address=None``, so the runner's local cluster uses a scheduler and
workers whose HTTP server is not started (:class:`QuietScheduler`,
:class:`QuietWorker`). With ``dashboard=True`` it is a ``LocalCluster`` with its
dashboard on ``127.0.0.1:8787`` (or a free port) and the link is reported. Results are gathered with
``distributed.as_completed`` and written to the :class:`SweepStore` by this
(client) process, one atomic file per point, so after a kill the store holds
exactly the points that finished and a rerun computes only the rest.

Threads: the LocalCluster's never exceed the cores. Each worker runs one task at
a time and its BLAS and OpenMP pools are limited to ``cores // workers`` threads
(at least one) by a worker plugin (:class:`WorkerThreadLimits`, threadpoolctl).
No thread-count variable is set anywhere: dask's default would write
``OMP_NUM_THREADS`` and friends into the calling process's environment before
spawning the workers, and the runner keeps them out.

Failures:

- an exception inside the model is caught on the worker and stored as an
  error record (its type and message); the sweep goes on;
- a worker that dies mid-task (e.g. killed, out of memory) is rescheduled by
  dask up to ``retries`` times (``distributed.scheduler.allowed-failures`` for a
  local cluster, and ``retries=`` on submit for errors outside the model); if it
  keeps dying, the point is run once more alone on the cluster (a death also
  fails the other tasks the worker held), and if it kills its worker again it is
  stored as an error record "worker died"; the sweep goes on.
  ``retry_errors=True`` recomputes stored error records. (On an
  existing scheduler its own ``allowed-failures`` and ``worker-saturation`` hold;
  with saturation above 1 a worker's death also counts against the tasks queued
  on it.)
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import dask
import xarray as xr
from distributed import (
    Client,
    LocalCluster,
    Nanny,
    Scheduler,
    SpecCluster,
    Worker,
    WorkerPlugin,
    as_completed,
)
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm

from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.options import PsdConvention
from rotorrandom.quantities import check_integer
from rotorrandom.sweep.grid import SweepDefinition
from rotorrandom.sweep.models import get_model, import_plugins
from rotorrandom.sweep.store import DamagedPoint, SweepStore, error_dataset

__all__ = [
    "DamagedPointWarning",
    "QuietScheduler",
    "QuietWorker",
    "SweepRun",
    "WorkerThreadLimits",
    "compute_point",
    "dask_client",
    "run_sweep",
]


class DamagedPointWarning(RotorRandomWarning):
    """A stored point file was damaged (truncated, empty, incomplete): it is computed again."""


class _NoHttpServer:
    """Mixin for a dask server: :meth:`start_http_server` starts nothing."""

    def start_http_server(self, routes, dashboard_address, default_port=0, ssl_options=None):
        """Start no HTTP server (no dashboard, ``/health`` or ``/metrics``): nothing listens.

        (dask's ``_stop_services`` skips a server without ``http_application``.)
        """


class QuietScheduler(_NoHttpServer, Scheduler):
    """A dask scheduler that listens only on its comm address (no HTTP server)."""


class QuietWorker(_NoHttpServer, Worker):
    """A dask worker that listens only on its comm address (no HTTP server)."""

#: Thread-pool variables dask would write into the calling process (kept out).
_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class WorkerThreadLimits(WorkerPlugin):
    """Limit every thread pool (BLAS, OpenMP) of each dask worker to ``threads``.

    Applied by threadpoolctl when the worker starts (and when a dead worker is
    replaced), in the worker's event-loop thread: the pools are process-wide.

    Parameters
    ----------
    threads : int
        Threads per pool in each worker.
    """

    def __init__(self, threads: int) -> None:
        self.threads = check_integer("threads", threads, minimum=1)

    def setup(self, worker) -> None:
        """Set the limits in the worker process (called by distributed)."""
        threadpool_limits(limits=self.threads)


def compute_point(model: str, parameters: dict, imports: tuple[str, ...] = ()) -> xr.Dataset:
    """Evaluate one point (runs on a worker); an exception becomes an error record.

    Parameters
    ----------
    model : str
        Registered model name.
    parameters : dict
        The point's validated parameters (JSON types).
    imports : tuple of str
        Modules that register models (imported on the worker too).

    Returns
    -------
    xarray.Dataset
        The model's result, or :func:`~rotorrandom.sweep.store.error_dataset`.
    """
    import_plugins(imports)
    spec = get_model(model)
    try:
        result = spec.compute(spec.parameters.model_validate(parameters))
        if not isinstance(result, xr.Dataset):
            raise TypeError(f"model {model!r} returned {type(result).__name__}, not a Dataset")
        return result
    except Exception as exc:  # recorded in the store; the sweep goes on
        return error_dataset(f"{type(exc).__name__}: {exc}")


@contextlib.contextmanager
def dask_client(
    scheduler: str | None = None,
    workers: int = 2,
    retries: int = 2,
    *,
    dashboard: bool = False,
    timeout: float = 10.0,
) -> Iterator:
    """A ``distributed.Client``: to ``scheduler`` if given, else to a new loopback cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:port``).
    workers : int
        Worker processes of the local cluster (one task at a time each), each with
        ``max(1, cores // workers)`` BLAS and OpenMP threads.
    retries : int
        Times a task whose worker died is rescheduled (local cluster only).
    dashboard : bool
        Serve the dask dashboard on 127.0.0.1 (local cluster); default off, and
        then no HTTP server listens at all.
    timeout : float
        Seconds to wait for ``scheduler`` to answer.

    Yields
    ------
    distributed.Client
    """
    if scheduler is not None:
        if not (isinstance(timeout, int | float) and math.isfinite(timeout) and timeout > 0):
            raise InputError(f"scheduler_timeout = {timeout!r}: allowed is a finite number > 0 [s]")
        try:
            # not the process's default client: a failed one would stay registered
            # (and taken by xarray, dask) after its error
            client = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InputError(
                f"--scheduler = {scheduler!r}: no dask scheduler answered within {timeout:g} s "
                f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}); "
                "allowed is the address of a running scheduler, e.g. tcp://127.0.0.1:8786"
            ) from None
        with client, client.as_current():
            yield client
        return
    if workers < 1:
        raise InputError(f"workers = {workers!r}: allowed is an integer >= 1 for a LocalCluster")
    threads = max(1, _cores() // workers)
    # dask sets its pre-spawn variables in this (the calling) process: keep the
    # thread variables out of them; the worker plugin limits the workers' pools
    pre_spawn = {
        k: v
        for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
        if k not in _THREAD_VARIABLES
    }
    with (
        # worker-saturation 1.0: a worker holds only the task it runs, so when it dies
        # no innocent queued task is counted as having been on it (allowed-failures)
        dask.config.set(
            {
                "distributed.scheduler.allowed-failures": retries,
                "distributed.scheduler.worker-saturation": 1.0,
                "distributed.nanny.pre-spawn-environ": pre_spawn,
            }
        ),
        _local_cluster(workers, dashboard) as cluster,
        Client(cluster, set_as_default=False) as client,
        client.as_current(),
    ):
        client.register_plugin(WorkerThreadLimits(threads), name="rotorrandom-thread-limits")
        yield client


#: Seconds to wait for the result of a future that ``as_completed`` has yielded.
_DONE_TIMEOUT = 120.0
#: Longest wait [s] for a point re-run alone after its worker died (the packaged sweeps'
#: points take seconds to a minute).
_ALONE_TIMEOUT = 1800.0


def _local_cluster(workers: int, dashboard: bool) -> SpecCluster:
    """A loopback cluster of ``workers`` processes of one thread; HTTP only with ``dashboard``."""
    if dashboard:
        return LocalCluster(
            n_workers=workers,
            processes=True,
            threads_per_worker=1,
            dashboard_address="127.0.0.1:8787",
            host="127.0.0.1",
        )
    # what LocalCluster(processes=True, threads_per_worker=1) builds, with quiet servers
    worker = {
        "cls": Nanny,
        "options": {
            "host": "127.0.0.1",
            "nthreads": 1,
            "worker_class": QuietWorker,
            "memory_limit": "auto",
            "silence_logs": logging.WARN,
        },
    }
    scheduler = {
        "cls": QuietScheduler,
        "options": {"host": "127.0.0.1", "port": 0, "dashboard": False,
                    "dashboard_address": None},
    }
    return SpecCluster(
        scheduler=scheduler,
        workers=dict.fromkeys(range(workers), worker),
        worker=worker,
        silence_logs=logging.WARN,
    )


@dataclass(frozen=True)
class SweepRun:
    """What a run did: the combined results, the counts of points, the damaged files."""

    combined: xr.Dataset
    computed: int
    reused: int
    failed: int
    damaged: tuple[DamagedPoint, ...] = ()


def run_sweep(
    sweep: SweepDefinition,
    out: str | os.PathLike[str],
    *,
    scheduler: str | None = None,
    workers: int = 2,
    retries: int = 2,
    retry_errors: bool = False,
    progress: bool = False,
    client=None,
    dashboard: bool = False,
    scheduler_timeout: float = 10.0,
    notify: Callable[[str], None] | None = None,
    psd_convention: PsdConvention = "two-sided-rad",
) -> SweepRun:
    """Compute the points of ``sweep`` missing from the store ``out``, then combine.

    The store is locked for the run (a second sweep on it is refused), its point
    files are checked (damaged ones are removed, reported and computed again),
    and a store this run created is removed if it fails before storing a point.

    Parameters
    ----------
    sweep : SweepDefinition
        From :func:`rotorrandom.sweep.grid.load_sweep`.
    out : path-like
        Store folder (created, or resumed if it holds the same sweep).
    scheduler : str, optional
        Address of an existing dask scheduler; default a local cluster.
    workers : int
        Local cluster worker processes; 0 computes in this process without dask.
    retries : int
        Reschedules of a task whose worker died.
    retry_errors : bool
        Recompute points stored as errors.
    progress : bool
        Show a tqdm progress bar.
    client : distributed.Client, optional
        Use this client (overrides ``scheduler`` and ``workers``).
    dashboard : bool
        Serve the dask dashboard of the local cluster on 127.0.0.1 (default off:
        nothing but dask's comm ports listens).
    scheduler_timeout : float
        Seconds to wait for ``scheduler`` before an InputError.
    notify : callable, optional
        Called with each message about the store (a damaged point file); default
        a :class:`DamagedPointWarning`.
    psd_convention : {"two-sided-rad", "one-sided-hz"}
        Convention of the spectra in ``combined.nc`` (:meth:`SweepStore.combine`).

    Returns
    -------
    SweepRun
    """
    workers = check_integer("workers", workers, minimum=0)
    retries = check_integer("retries", retries, minimum=0)

    def say(message: str) -> None:
        if notify is None:
            warnings.warn(message, DamagedPointWarning, stacklevel=3)
        else:
            notify(message)

    store = SweepStore(out)
    with contextlib.ExitStack() as stack:
        if client is None and scheduler is not None:  # fail fast, before the store exists
            client = stack.enter_context(
                dask_client(scheduler, retries=retries, timeout=scheduler_timeout)
            )
        stack.enter_context(store.session(sweep))
        complete, damaged = store.verify(sweep)
        for problem in damaged:
            say(str(problem))
        done = {k for k, status in complete.items() if not (retry_errors and status == "error")}
        todo = [p for p in sweep.points if p.key not in done]
        by_key = {p.key: p for p in todo}
        failed = 0
        bar = stack.enter_context(
            tqdm(total=len(todo), desc="sweep", unit="point", disable=not progress)
        )

        def record(key: str, result: xr.Dataset) -> None:
            nonlocal failed
            failed += result.attrs.get("status") == "error"
            store.write(by_key[key], result)
            bar.update(1)

        if todo and workers == 0 and client is None:
            for point in todo:
                record(point.key, compute_point(sweep.model, point.parameters, sweep.imports))
        elif todo:
            import_plugins(sweep.imports)
            get_model(sweep.model)
            if client is None:
                client = stack.enter_context(
                    dask_client(workers=workers, retries=retries, dashboard=dashboard)
                )
                if dashboard and notify is not None:
                    notify(f"dask dashboard: {client.dashboard_link}")
            _run_on_dask(client, sweep, todo, retries, record)
        combined = store.combine(sweep, psd_convention)
    return SweepRun(combined, len(todo), len(sweep.points) - len(todo), failed, tuple(damaged))


def _run_on_dask(client, sweep, todo, retries, record) -> None:
    def submit(point, key):
        return client.submit(
            compute_point,
            sweep.model,
            point.parameters,
            sweep.imports,
            key=key,
            retries=retries,
            pure=False,
        )

    futures = {submit(point, f"sweep-point-{point.key}"): point for point in todo}
    died = []
    for future in as_completed(futures):
        point = futures[future]
        try:
            # done by now (as_completed yields finished futures); the timeout guards the
            # case seen once on a loaded 2-core machine, a future of a dead worker's task
            # yielded but never resolved, which hung the sweep (and its test) for good
            result = future.result(timeout=_DONE_TIMEOUT)
        except Exception:  # KilledWorker after the retries, or unresolved: decided below
            died.append(point)
        else:
            record(point.key, result)
        future.release()
    # A worker's death is counted against every task it held, so an innocent point
    # queued or finishing on it can fail with the culprit (seen with one worker and
    # retries=0). Each such point is therefore run once more, alone on the cluster:
    # only a point that kills its worker by itself is recorded as "worker died".
    for point in died:
        future = submit(point, f"sweep-point-{point.key}-alone")
        try:
            # bounded too: a future of a dead worker's task has been seen never to
            # resolve (a test hung here for its whole 600 s limit); a point alone on the
            # cluster that runs this long is recorded as failed rather than waited on
            result = future.result(timeout=_ALONE_TIMEOUT)
        except Exception as exc:
            result = error_dataset(f"worker died: {type(exc).__name__}: {exc}")
        record(point.key, result)
        future.release()
