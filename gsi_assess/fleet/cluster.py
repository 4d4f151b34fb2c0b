"""Where the work runs: a Dask ``LocalCluster`` on this machine, or an existing cluster.

The default needs no set-up: one worker process per core, one thread each. ``scheduler=ADDRESS``
(``gsi-assess batch --scheduler tcp://host:8786``) connects to a running cluster instead — started
with ``dask scheduler`` and ``dask worker ADDRESS --nthreads 1`` on machines that have gsi-assess,
its plugins and the dossiers (same paths) installed and mounted.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator

from ..errors import UserError

DEFAULT_CONNECT_TIMEOUT_S = 10.0

LOCAL_WORKER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                       "distributed.nanny.pre-spawn-environ.PYTHONSAFEPATH": "1"}
"""Dask config for the local workers. ``PYTHONSAFEPATH=1`` (Python's ``-P``): a worker process starts
as ``python -c …``, which would put the folder the batch was started in first on its ``sys.path``
before anything is imported, so a package there named like a standard module (``multiprocessing/``)
would run in the worker; with it, only installed code runs. Dask sets MALLOC_TRIM_THRESHOLD_=65536 in its worker processes
to hand freed memory back to the system early; setting it also switches off glibc's dynamic mmap
threshold, so every large numpy temporary is mapped and faulted in afresh. The grid's blocks are
about 1.8 times slower with it (measured on 2^18-schedule blocks), so local workers run with glibc's
defaults. For a cluster started by hand: ``MALLOC_TRIM_THRESHOLD_`` unset via the same config key,
or ``DASK_DISTRIBUTED__NANNY__PRE_SPAWN_ENVIRON__MALLOC_TRIM_THRESHOLD_=None``."""


def local_cores() -> int:
    """Cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def worker_count(client) -> int:
    """Workers currently connected to ``client``'s scheduler."""
    try:
        info = client.scheduler_info(n_workers=-1)  # all of them, not the first few
    except TypeError:  # older distributed
        info = client.scheduler_info()
    return len(info.get("workers", {}))


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, *, workers: int | None = None, processes: bool = True,
                threads_per_worker: int = 1, connect_timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S,
                dashboard: str | None = None) -> Iterator:
    """A ``distributed.Client``: connected to ``scheduler``, or to a new ``LocalCluster``.

    :param workers: local workers (default: one per core); ignored with ``scheduler``.
    :param processes: local workers as processes (default) or threads in this process.
    :param dashboard: address of the local cluster's dashboard (e.g. ``:8787``); by default none is
        started, and the scheduler's HTTP endpoint takes a free port (never the fixed 8787 another
        program may hold: "Port 8787 is already in use").
    :raises UserError: if the scheduler cannot be reached, or has no worker, within ``connect_timeout_s``.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - a dependency of gsi-assess
        raise UserError("gsi-assess batch needs Dask distributed, which is not installed",
                        hint="pip install 'dask[distributed]'") from exc

    if scheduler:
        try:
            client = Client(scheduler, timeout=connect_timeout_s, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise UserError(f"cannot connect to the Dask scheduler at {scheduler} within "
                            f"{connect_timeout_s:g} s ({type(exc).__name__}: {exc})",
                            hint="check the address (e.g. tcp://127.0.0.1:8786) and that `dask scheduler` "
                                 "runs there") from None
        try:
            try:
                client.wait_for_workers(1, timeout=connect_timeout_s)
            except (TimeoutError, OSError):
                raise UserError(f"the Dask scheduler at {scheduler} has no workers (waited {connect_timeout_s:g} s)",
                                hint="start at least one with `dask worker ADDRESS --nthreads 1`") from None
            yield client
        finally:
            client.close()
        return

    import dask

    n = workers if workers is not None else local_cores()
    if n < 1:
        raise UserError(f"--workers must be at least 1, got {n}")
    with dask.config.set(LOCAL_WORKER_CONFIG):
        http = {"dashboard": False, "dashboard_address": ":0"} if dashboard is None else {
            "dashboard": True, "dashboard_address": dashboard}
        cluster = LocalCluster(n_workers=n, threads_per_worker=threads_per_worker, processes=processes,
                               dashboard_address=http["dashboard_address"], silence_logs=logging.ERROR,
                               scheduler_kwargs=http)
    try:
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def describe(client) -> str:
    """One line saying where the work runs."""
    cluster = getattr(client, "cluster", None)
    n = worker_count(client)
    kind = "local cluster" if cluster is not None else "cluster"
    return f"{kind} at {client.scheduler.address} with {n} worker(s)"
