"""One executor interface for local worker processes and a Dask distributed cluster.

Both follow the ``concurrent.futures`` protocol: ``submit(fn, *args) -> future`` and
``as_completed(futures) -> iterator of futures``, each future with ``.result()``. The sweep
driver (mbs.sweep.run) has a single code path for both.

- ``LocalExecutor(workers)``: ``concurrent.futures.ProcessPoolExecutor``; each worker limits
  its BLAS / OpenMP pools to ``cores // workers`` threads so that N workers do not
  oversubscribe the cores.
- ``DaskExecutor(address)``: ``distributed.Client(address)``; ``submit(..., pure=False)`` so
  that two identical cases are still two runs. dask.distributed is the optional extra
  ``cluster`` (``pip install "cadfem-mbs[cluster]"``), imported only here and only on use.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import re
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Protocol

from cadfem.errors import InputError

_ADDRESS = re.compile(r"^(tcp|tls|inproc|ws|wss|ucx)://[^\s]+$")


class FutureLike(Protocol):
    def result(self, timeout: float | None = None) -> Any: ...


class Executor(Protocol):
    """What the sweep driver needs from an executor."""

    #: parallel slots (processes, or Dask worker threads), for the report
    workers: int
    #: "local" or the scheduler address
    scheduler: str

    def submit(self, fn: Callable[..., Any], *args: Any) -> FutureLike: ...

    def as_completed(self, futures: Iterable[FutureLike]) -> Iterator[FutureLike]: ...

    def close(self) -> None: ...


def available_cores() -> int:
    """CPU cores this process may run on (affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover (macOS, Windows)
        return max(1, os.cpu_count() or 1)


def _limit_threads(n: int) -> None:
    """Worker initializer: at most ``n`` BLAS / OpenMP threads in this process."""
    from threadpoolctl import threadpool_limits

    os.environ["OMP_NUM_THREADS"] = str(n)
    os.environ.setdefault("NUMBA_NUM_THREADS", str(n))
    threadpool_limits(n)


class LocalExecutor:
    """``workers`` local worker processes (``concurrent.futures.ProcessPoolExecutor``)."""

    def __init__(self, workers: int, threads: int | None = None) -> None:
        """threads : BLAS / OpenMP threads per worker (default: the cores shared out, cores // workers)."""
        if workers < 1:
            raise InputError(f"--workers {workers}: must be at least 1")
        if threads is not None and threads < 1:
            raise InputError(f"threads per worker = {threads}: must be at least 1")
        self.workers = int(workers)
        self.scheduler = "local"
        threads = max(1, available_cores() // self.workers) if threads is None else int(threads)
        self._pool = cf.ProcessPoolExecutor(max_workers=self.workers, initializer=_limit_threads,
                                            initargs=(threads,))

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        return self._pool.submit(fn, *args)

    def as_completed(self, futures: Iterable[cf.Future]) -> Iterator[cf.Future]:
        return cf.as_completed(list(futures))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Cases as tasks on a running Dask distributed scheduler at ``address``."""

    def __init__(self, address: str, *, timeout_s: float = 10.0) -> None:
        if not _ADDRESS.match(address):
            raise InputError(f"--scheduler {address!r}: expected tcp://HOST:PORT "
                             f"(or another Dask address such as tls://HOST:PORT)")
        try:
            import distributed
        except ImportError:
            raise InputError("--scheduler needs dask.distributed, the optional extra 'cluster': "
                             "pip install \"cadfem-mbs[cluster]\"") from None
        self._distributed = distributed
        try:
            self._client = distributed.Client(address, timeout=f"{timeout_s}s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {address}: cannot connect ({type(exc).__name__}: {exc})") from None
        self.scheduler = address
        info = self._client.scheduler_info()
        self.workers = int(sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))
        if self.workers < 1:
            self._client.close()
            raise InputError(f"--scheduler {address}: the scheduler has no workers; start some with "
                             f"'dask worker {address}'")

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self._client.submit(fn, *args, pure=False)

    def as_completed(self, futures: Iterable[Any]) -> Iterator[Any]:
        return iter(self._distributed.as_completed(list(futures), loop=self._client.loop))

    def close(self) -> None:
        self._client.close()


def make_executor(*, scheduler: str | None, workers: int | None, n_cases: int) -> Executor:
    """A DaskExecutor when ``scheduler`` is given, else a LocalExecutor with ``workers``
    processes (default ``min(cores, n_cases)``)."""
    if scheduler:
        return DaskExecutor(scheduler)
    if workers is None:
        workers = max(1, min(available_cores(), n_cases))
    return LocalExecutor(workers)
