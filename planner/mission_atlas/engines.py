"""Where an atlas's chunks run: a registry ``{engine: runner}``.

``"local"``: in this process, chunk after chunk (the default; no set-up). ``"processes"``: a
``concurrent.futures.ProcessPoolExecutor`` of ``workers`` processes started with **spawn** (never
fork: the parent may hold threads and casadi/numba state). ``"dask"``: a ``distributed.Client`` —
the ``client`` given, or one connected to ``scheduler`` (``tcp://HOST:PORT``, given up after
:data:`CONNECT_TIMEOUT` s with an :class:`InputError`), or a ``LocalCluster`` of ``workers`` worker
processes (one thread each) started for the run and closed after it. Dask re-runs the chunks of a
worker that dies.

Each task is one chunk; it carries the chunk and the pickled mission (~25 kB, ~1 ms to read back),
so a worker rebuilds the mission (its arm, its tasks' geometry) without reading any file; Dask
receives it once per worker (``scatter``). Every runner calls ``done(chunk, rows)`` in this
process as chunks finish, in any order; the caller puts the rows in cell order. On an exception or
Ctrl-C the runner cancels what is left, closes what it started and re-raises.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

import pyarrow as pa

from planner.problem.mission_spec import Mission
from robot.core.checks import echo
from robot.core.errors import InputError

from .cells import Chunk
from .levels import solve_chunk

#: How long [s] connecting to a Dask scheduler may take before the run gives up.
CONNECT_TIMEOUT = 10.0
Done = Callable[[Chunk, pa.Table], None]


@dataclass(frozen=True)
class EngineOptions:
    """How to run: ``workers`` (processes; None: the machine's CPU count), a Dask ``client`` or
    ``scheduler`` address (engine "dask" only)."""

    workers: int | None = None
    client: Any = None
    scheduler: str | None = None


def _cpus() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def check_options(engine: str, opts: EngineOptions) -> None:
    """An :class:`InputError` for an unknown engine or an option the engine does not take."""
    if engine not in ENGINES:
        raise InputError(f"engine: expected one of {', '.join(map(repr, ENGINES))}, got {echo(engine)}")
    w = opts.workers
    if w is not None and (isinstance(w, bool) or not isinstance(w, int) or w < 1):
        raise InputError(f"workers: expected a whole number of worker processes >= 1, got {echo(w)}")
    if engine == "local" and w is not None:
        raise InputError("workers: the local engine runs in this process (expected engine='processes' or 'dask' with workers)")
    if engine != "dask" and (opts.client is not None or opts.scheduler is not None):
        raise InputError("client / scheduler: only with engine='dask'")
    if opts.client is not None and opts.scheduler is not None:
        raise InputError("client / scheduler: give one (a Client, or the address of a scheduler to connect to), not both")
    if opts.client is not None and w is not None:
        raise InputError("workers: the given Dask client's cluster has its own workers (expected no workers with client)")
    s = opts.scheduler
    if s is not None and (not isinstance(s, str) or "://" not in s or not s.split("://", 1)[1]):
        raise InputError(f"scheduler: expected a Dask scheduler address like tcp://HOST:PORT, got {echo(s)}")


def _work(payload: bytes, chunk: Chunk) -> tuple[int, pa.Table]:
    """A process-pool task: the chunk's rows from the pickled mission."""
    return chunk.id, solve_chunk(pickle.loads(payload), chunk)


def _work_dask(mission: Mission, chunk: Chunk) -> tuple[int, pa.Table]:
    """A Dask task: the chunk's rows from the worker's copy of the mission."""
    return chunk.id, solve_chunk(mission, chunk)


def _ignore_sigint() -> None:
    """A pool worker leaves Ctrl-C to the parent (which cancels and shuts the pool down)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_local(mission: Mission, todo: Sequence[Chunk], done: Done, opts: EngineOptions) -> dict[str, Any]:
    for c in todo:
        done(c, solve_chunk(mission, c))
    return {"workers": 1}


def run_processes(mission: Mission, todo: Sequence[Chunk], done: Done, opts: EngineOptions) -> dict[str, Any]:
    n = opts.workers or _cpus()
    if not todo:
        return {"workers": n}
    payload = pickle.dumps(mission)
    by_id = {c.id: c for c in todo}
    ex = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint)
    try:
        pending: set[Future[Any]] = {ex.submit(_work, payload, c) for c in todo}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                cid, rows = f.result()
                done(by_id[cid], rows)
    except BaseException:
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    ex.shutdown(wait=True)
    return {"workers": n}


def _connect(scheduler: str) -> Any:
    from distributed import Client

    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise InputError(f"{scheduler}: no Dask scheduler answered within {CONNECT_TIMEOUT:g} s ({type(exc).__name__}; "
                         "expected a running dask-scheduler at tcp://HOST:PORT)") from None


def _local_cluster(n: int) -> tuple[Any, Any]:
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    try:
        return cluster, Client(cluster)
    except BaseException:
        cluster.close()
        raise


def run_dask(mission: Mission, todo: Sequence[Chunk], done: Done, opts: EngineOptions) -> dict[str, Any]:
    cluster = None
    if opts.client is not None:
        client, own = opts.client, False
    elif opts.scheduler is not None:
        client, own = _connect(opts.scheduler), True
    else:
        cluster, client = _local_cluster(opts.workers or _cpus())
        own = True
    futures: list[Any] = []
    try:
        info = {"workers": len(client.scheduler_info().get("workers", {})), "scheduler": client.scheduler.address}
        if todo:
            from distributed import as_completed

            by_id = {c.id: c for c in todo}
            m = client.scatter(mission, broadcast=True, hash=False)  # a key of its own: not one a past run is releasing
            futures = [client.submit(_work_dask, m, c, pure=False) for c in todo]
            for f in as_completed(futures):
                cid, rows = f.result()
                done(by_id[cid], rows)
        return info
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        if own:
            client.close()
        if cluster is not None:
            cluster.close()


#: engine -> runner ``(mission, chunks to run, done, options) -> facts for the settings``.
ENGINES: dict[str, Callable[[Mission, Sequence[Chunk], Done, EngineOptions], dict[str, Any]]] = {
    "local": run_local, "processes": run_processes, "dask": run_dask,
}
