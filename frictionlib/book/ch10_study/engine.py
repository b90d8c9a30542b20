"""Running setups on dask.distributed: chunks of one control period, results into the store, resume.

:func:`run_setups` evaluates every setup the store does not hold yet. The
setups are grouped into chunks (:func:`chunks`: one control period each, at
most ``max_chunk_setups`` setups and ``chunk_samples`` runs x samples, so a
chunk is one batched simulation per stage that fits in memory); each chunk
is one dask task. Where it runs:

- ``scheduler="serial"``: in this process, one chunk after the other (the reference);
- a scheduler address (argument, or the environment variable
  ``FRICTIONLIB_DASK_SCHEDULER``): the cluster behind it;
- neither: a :class:`dask.distributed.LocalCluster` on this machine with
  ``workers`` single-threaded worker processes (nothing to install or start).

Before using an address, :func:`check_scheduler` asks it who it is and gives up after
``CONNECT_TIMEOUT`` seconds (dask's own connect can wait for ever on a listener that never answers):
an address with no dask scheduler behind it raises :class:`SchedulerUnreachable`, one line naming it.

The client writes each chunk's records as it completes, so a run stopped at
any point (or a worker killed: its chunk is retried on another worker) keeps
every finished record, and the rerun computes only what is missing. The
chunking depends only on the setups still to run, and a setup's result does
not depend on the chunk it shares (each run of a batch is independent), so
any split of the work gives the same store.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import os
import socket

from frictionlib.book.ch10_study.evaluate import RUNS, StudyBase, evaluate_chunk
from frictionlib.book.ch10_study.store import StudyStore, setup_key

__all__ = ["SCHEDULER_ENV", "SERIAL", "CONNECT_TIMEOUT", "SchedulerUnreachable", "check_scheduler", "chunks", "client_for",
           "LazyClient", "pending", "run_setups"]

#: the environment variable naming a dask scheduler address
SCHEDULER_ENV = "FRICTIONLIB_DASK_SCHEDULER"
SERIAL = "serial"
#: seconds to wait for a dask scheduler to answer before giving up
CONNECT_TIMEOUT = 10.0


class SchedulerUnreachable(ConnectionError):
    """No dask scheduler answered at the address (the message is one line naming it)."""


def check_scheduler(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Raise :class:`SchedulerUnreachable` unless a dask scheduler at ``address`` answers within ``timeout`` s."""
    from distributed.comm import connect, parse_address, parse_host_port

    async def identity():
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    expected = f"a dask scheduler at {address}"
    try:                            # own thread and event loop: works under a running loop (a notebook) too
        scheme, location = parse_address(address)
        if scheme == "tcp":         # a refused port fails at once (dask would retry until the timeout)
            socket.create_connection(parse_host_port(location), timeout=timeout).close()
        with concurrent.futures.ThreadPoolExecutor(1) as pool:
            reply = pool.submit(asyncio.run, asyncio.wait_for(identity(), timeout)).result()
    except Exception as exc:        # whatever the other end does (refuses, never answers, speaks another protocol)
        reason = f"no answer within {timeout:g} s" if isinstance(exc, (asyncio.TimeoutError, socket.timeout)) else (
            (str(exc).splitlines() or [type(exc).__name__])[0])
        raise SchedulerUnreachable(f"expected {expected}, but: {reason}") from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise SchedulerUnreachable(f"expected {expected}, but what answered is not a dask scheduler")


def _samples(setup: dict, base: StudyBase) -> int:
    return int(round(base.settings["duration"] / setup["control_period"])) + 1


def chunks(setups, base: StudyBase) -> list[list[dict]]:
    """The setups grouped by control period (in their order), each group cut to the memory bound."""
    runs = 2 * int(base.settings["gain_bound"]["points"]) * len(base.settings["tuning_seeds"])
    runs = max(runs, len(RUNS) * len(base.settings["evaluation_seeds"]))
    groups: dict[float, list] = {}
    for s in setups:
        groups.setdefault(s["control_period"], []).append(s)
    out = []
    for period in sorted(groups):
        group = groups[period]
        per = max(1, min(int(base.settings["max_chunk_setups"]),
                         int(base.settings["chunk_samples"]) // (runs * _samples(group[0], base))))
        out += [group[i:i + per] for i in range(0, len(group), per)]
    return out


def _evaluate(chunk, base):
    return [(setup_key(s, base), s, r) for s, r in zip(chunk, evaluate_chunk(chunk, base))]


@contextlib.contextmanager
def client_for(scheduler: str | None = None, workers: int = 2, timeout: float = CONNECT_TIMEOUT):
    """A dask client: on ``scheduler`` (or ``$FRICTIONLIB_DASK_SCHEDULER``; checked by :func:`check_scheduler`
    within ``timeout`` s), else on a new LocalCluster of ``workers`` (>= 1) processes."""
    import dask
    from dask.distributed import Client, LocalCluster

    address = scheduler or os.environ.get(SCHEDULER_ENV)
    if address:
        check_scheduler(address, timeout)
        with Client(address, timeout=timeout) as client:
            yield client
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    # dask sets MALLOC_TRIM_THRESHOLD_ in its workers, which turns off glibc's adaptive mmap threshold: every
    # large array of a batched run is then a fresh mmap, and the workers spend a third of their time in
    # page faults. The study's workers keep glibc's defaults (results are the same either way).
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}), \
            LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        with Client(cluster) as client:
            yield client


class LazyClient:
    """A dask client made on first use (:func:`client_for`): a rerun on a full store starts no cluster.

    Use it as a context manager; ``get()`` returns the client, starting it the first time.
    """

    def __init__(self, scheduler: str | None = None, workers: int = 2):
        self.scheduler, self.workers = scheduler, workers
        self._context = self._client = None

    def get(self):
        if self._client is None:
            self._context = client_for(self.scheduler, self.workers)
            self._client = self._context.__enter__()
        return self._client

    def __enter__(self) -> "LazyClient":
        return self

    def __exit__(self, *exc):
        if self._context is not None:
            self._context.__exit__(*exc)
            self._context = self._client = None
        return False


def pending(setups, base: StudyBase, store: StudyStore) -> list[dict]:
    """The distinct setups the store does not hold yet, in their order."""
    seen, out = set(), []
    for s in setups:
        key = setup_key(s, base)
        if key not in seen and not store.has(key):
            seen.add(key)
            out.append(s)
    return out


def run_setups(setups, base: StudyBase, store: StudyStore, scheduler: str | None = None, workers: int = 2,
               progress: bool = False, client=None) -> list[dict]:
    """Evaluate what the store lacks (see the module docstring); returns the records of ``setups``, in order.

    ``client``: an existing dask client, or a :class:`LazyClient` (started only if something is to be
    computed), to use (else one is made by :func:`client_for`, unless serial).
    """
    todo = chunks(pending(setups, base, store), base)
    bar = None
    if progress and todo:
        from tqdm import tqdm
        bar = tqdm(total=sum(len(c) for c in todo), unit="setup", desc="study")

    def keep(results):
        for key, setup, record in results:
            store.write(key, setup, record)
        if bar is not None:
            bar.update(len(results))

    try:
        if todo and (scheduler == SERIAL and client is None):
            for chunk in todo:
                keep(_evaluate(chunk, base))
        elif todo:
            from dask.distributed import as_completed

            if isinstance(client, LazyClient):
                client = client.get()
            context = contextlib.nullcontext(client) if client is not None else client_for(scheduler, workers)
            with context as c:
                shared = c.scatter(base, broadcast=True)
                futures = c.map(_evaluate, todo, base=shared, pure=False, retries=3)
                for future in as_completed(futures):
                    keep(future.result())
    finally:
        if bar is not None:
            bar.close()
    return [store.read(setup_key(s, base)) for s in setups]
