"""Where sweep points run: this process, a local process pool, any executor, or a Dask cluster.

Everything here speaks the :class:`concurrent.futures.Executor` protocol (``submit`` returning a
:class:`concurrent.futures.Future`), so a sweep waits on its points with
:func:`concurrent.futures.as_completed` whatever runs them:

- :class:`SerialExecutor` runs each call at submission, in this process (debugging, profiling,
  one core);
- :class:`concurrent.futures.ProcessPoolExecutor` (the default, ``workers = os.cpu_count()``);
- any object with a compatible ``submit`` (a thread pool, ``mpi4py.futures``, ...);
- a Dask distributed cluster through ``distributed.Client(address).get_executor()``.

Point functions and their arguments must be picklable (top-level functions) for every executor
but the serial one.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
from collections.abc import Callable, Iterator
from typing import Any, Protocol, runtime_checkable

from locopower.errors import ConfigError


@runtime_checkable
class SubmitExecutor(Protocol):
    """What a sweep needs from an executor: ``submit(fn, *args, **kwargs) -> Future``."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future: ...


class SerialExecutor(cf.Executor):
    """Run every submitted call immediately in the calling process; futures come back done.

    Exceptions raised by the call are stored in the future (``future.result()`` re-raises them),
    as with any other executor. ``KeyboardInterrupt`` propagates at once.
    """

    def __init__(self) -> None:
        self._shutdown = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        if self._shutdown:
            raise RuntimeError("cannot submit to a SerialExecutor after shutdown()")
        future: cf.Future = cf.Future()
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shutdown = True


def default_workers() -> int:
    """Worker count used when none is given: ``os.cpu_count()`` (at least 1)."""
    return max(1, os.cpu_count() or 1)


def _check_workers(workers: int) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(
            f"--workers={workers!r}: the number of worker processes must be an integer >= 1 "
            f"(this machine has {default_workers()} CPUs; 1 runs in this process)."
        )
    return workers


@contextlib.contextmanager
def open_executor(
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    executor: SubmitExecutor | None = None,
) -> Iterator[SubmitExecutor]:
    """Context manager yielding an executor for a sweep, and shutting down what it started.

    Parameters
    ----------
    workers
        Local worker processes; ``None`` means ``os.cpu_count()``, ``1`` runs the points serially
        in this process (:class:`SerialExecutor`).
    scheduler
        Address of a running Dask distributed scheduler (``"tcp://host:8786"``); the points run on
        its workers, which need ``locopower`` installed. Exclusive with ``workers``.
    executor
        An executor you manage yourself (not shut down here). Exclusive with the other two.

    Raises
    ------
    ConfigError
        For conflicting choices, a bad worker count or an unreachable scheduler.
    """
    given = [n for n, v in (("workers", workers), ("scheduler", scheduler)) if v is not None]
    if executor is not None and given:
        raise ConfigError(f"pass either an executor or {' / '.join(given)}, not both.")
    if scheduler is not None and workers is not None:
        raise ConfigError(
            "--workers and --scheduler exclude each other: with --scheduler the Dask cluster's "
            "workers run the points; size the cluster instead."
        )
    if executor is not None:
        if not isinstance(executor, SubmitExecutor):
            raise ConfigError(
                f"executor {executor!r} has no submit(fn, *args) method; pass a "
                "concurrent.futures.Executor-like object."
            )
        yield executor
        return
    if scheduler is not None:
        with dask_executor(scheduler) as ex:
            yield ex
        return
    n = default_workers() if workers is None else _check_workers(workers)
    if n == 1:
        with SerialExecutor() as ex:
            yield ex
        return
    pool = cf.ProcessPoolExecutor(max_workers=n)
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def dask_executor(address: str, *, timeout_s: float = 10.0) -> Iterator[cf.Executor]:
    """Connect to the Dask scheduler at ``address`` and yield its ``concurrent.futures`` executor.

    The client is closed on exit (the cluster itself keeps running). Tasks are submitted with
    ``pure=False`` so repeated points are not merged by Dask's key hashing.

    Raises
    ------
    ConfigError
        If the scheduler cannot be reached within ``timeout_s`` seconds.
    """
    import distributed  # lazy: importing distributed costs about a second

    try:
        client = distributed.Client(address, timeout=timeout_s)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(
            f"--scheduler {address!r}: cannot reach a Dask scheduler there within {timeout_s:g} s "
            f"({exc}); start one with `dask scheduler` and `dask worker ADDRESS`, or leave "
            "--scheduler out to use local processes."
        ) from None
    ex = client.get_executor(pure=False)
    try:
        yield ex
        ex.shutdown(wait=True)
    except BaseException:
        ex.shutdown(wait=False)  # cancel what is still queued on the cluster
        raise
    finally:
        client.close()
