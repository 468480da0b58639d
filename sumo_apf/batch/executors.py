"""Run independent tasks in parallel processes: a local process pool or a Dask cluster.

Parallelism is processes, never threads: libsumo holds one simulation per process (DESIGN.md).
Both executors take a picklable module-level function and a list of picklable items and yield
``(index, outcome)`` pairs in completion order, where ``outcome`` is the function's return value or
the exception that stopped it (a dead worker included), so one bad task never stops the others.

- ``local``: :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn`` start method
  (libsumo and ``fork`` do not mix). A worker that dies (segfault, ``os._exit``, OOM kill) breaks
  the whole pool; the tasks it took down with it are re-run one at a time in a fresh pool, so the
  one that kills its worker again is the only one that fails (it costs at most its own task).
- ``dask``: ``dask.distributed.Client(address)`` for an existing cluster (its workers must have
  ``sumo_apf`` installed), else a ``LocalCluster`` of single-threaded worker processes.
  A task whose worker dies is retried by Dask and reported as ``KilledWorker`` after
  ``distributed.scheduler.allowed-failures`` deaths.
Reference: Python docs, concurrent.futures; Dask docs, dask.distributed "Futures".
"""
from __future__ import annotations

import logging
import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Protocol

from sumo_apf.errors import InputError

EXECUTOR_KINDS: tuple[str, ...] = ("local", "dask")
#: One BLAS/OpenMP thread per worker process (what Dask's nanny sets for its workers too): the
#: episode's small matrices gain nothing from threads, and N workers x N threads oversubscribe.
_WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class ExecutorSpec:
    """Which executor and how big: ``workers`` None = os.cpu_count(); ``address`` dask only."""
    kind: str = "local"
    workers: int | None = None
    address: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in EXECUTOR_KINDS:
            raise InputError(f"executor kind {self.kind!r} is unknown "
                             f"(known: {', '.join(EXECUTOR_KINDS)})")
        if self.workers is not None and (isinstance(self.workers, bool)
                                         or not isinstance(self.workers, int)
                                         or self.workers < 1):
            raise InputError(f"executor workers: expected an integer >= 1, got {self.workers!r}")
        if self.address is not None and self.kind != "dask":
            raise InputError(f"executor address {self.address!r} needs kind 'dask', "
                             f"not {self.kind!r}")

    @property
    def n_workers(self) -> int:
        """The worker count, with the default resolved."""
        return self.workers or os.cpu_count() or 1


Outcome = Any  # the task's return value, or the BaseException that stopped it


class Executor(Protocol):
    """What both executors offer (used as a context manager)."""

    def imap_unordered(self, fn: Callable[[Any], Any],
                       items: Sequence[Any]) -> Iterator[tuple[int, Outcome]]:
        """``(index into items, outcome)`` for every item, in completion order."""

    def __enter__(self) -> Executor: ...

    def __exit__(self, *exc: object) -> None: ...


class LocalExecutor:
    """A ``spawn`` process pool of ``workers`` processes, rebuilt when a worker dies."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._context = multiprocessing.get_context("spawn")
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        # workers are spawned on demand and inherit the environment: keep it set while open
        self._saved_env = {k: os.environ.get(k) for k in _WORKER_ENV}
        os.environ.update(_WORKER_ENV)
        self._pool = self._new_pool()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        for key, value in self._saved_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=self._context)

    def _rebuild(self) -> None:
        assert self._pool is not None
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = self._new_pool()

    def imap_unordered(self, fn: Callable[[Any], Any],
                       items: Sequence[Any]) -> Iterator[tuple[int, Outcome]]:
        """At most ``workers`` tasks in flight (so a broken pool has at most that many suspects);
        suspects of a broken pool are re-run alone before anything else is submitted."""
        assert self._pool is not None, "use LocalExecutor as a context manager"
        pending: deque[int] = deque(range(len(items)))
        suspects: deque[int] = deque()
        in_flight: dict[Future, int] = {}
        while pending or suspects or in_flight:
            if suspects:
                if not in_flight:
                    i = suspects.popleft()
                    in_flight[self._pool.submit(fn, items[i])] = i
            else:
                while pending and len(in_flight) < self.workers:
                    i = pending.popleft()
                    in_flight[self._pool.submit(fn, items[i])] = i
            done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
            if any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                done, _ = wait(in_flight)  # a broken pool fails every future still in flight
            broken = [in_flight[f] for f in done if isinstance(f.exception(), BrokenProcessPool)]
            for f in done:
                i = in_flight.pop(f)
                if not isinstance(f.exception(), BrokenProcessPool):
                    yield i, f.exception() or f.result()
            if len(broken) == 1:
                yield broken[0], BrokenProcessPool(
                    "the worker process running this task died (killed or crashed)")
            elif broken:
                suspects.extend(sorted(broken))
            if broken:
                self._rebuild()


class DaskExecutor:
    """A ``dask.distributed`` client: to ``address`` when given, else to a LocalCluster of
    ``workers`` single-threaded processes (started here, closed on exit)."""

    def __init__(self, workers: int, address: str | None) -> None:
        self.workers = workers
        self.address = address
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskExecutor:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as e:
            raise InputError(f"executor kind 'dask' needs dask.distributed "
                             f"(pip install 'sumo-apf[dask]'): {e}") from None
        if self.address is None:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.address)
            except (OSError, TimeoutError, ValueError) as e:
                raise InputError(f"executor address {self.address!r}: cannot connect to the "
                                 f"Dask scheduler ({type(e).__name__}: {e})") from None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def imap_unordered(self, fn: Callable[[Any], Any],
                       items: Sequence[Any]) -> Iterator[tuple[int, Outcome]]:
        """Every item submitted at once (the scheduler balances them); ``pure=False``: the same
        item twice is two tasks."""
        from dask.distributed import as_completed
        assert self._client is not None, "use DaskExecutor as a context manager"
        futures = [self._client.submit(fn, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for f in as_completed(futures):
                try:
                    yield index[f.key], f.result()
                except Exception as e:  # the task's own exception, or KilledWorker
                    yield index[f.key], e
        finally:
            self._client.cancel([f for f in futures if not f.done()])


def open_executor(spec: ExecutorSpec, max_workers: int | None = None) -> Executor:
    """The executor of ``spec`` (a context manager), with no more than ``max_workers`` workers
    where fewer tasks than workers would leave some idle."""
    workers = min(spec.n_workers, max_workers) if max_workers else spec.n_workers
    if spec.kind == "dask":
        return DaskExecutor(max(workers, 1), spec.address)
    return LocalExecutor(max(workers, 1))
