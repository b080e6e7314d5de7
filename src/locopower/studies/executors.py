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

Local worker processes die with the sweep that started them (:func:`_die_with_parent`): on
Linux the kernel kills them when their parent dies (``prctl(PR_SET_PDEATHSIG, SIGKILL)``), and on
every platform a watchdog thread in each worker exits when its parent process id changes (the
parent died and the worker was re-parented). Without this, ``kill -9`` of a sweep left its
workers running as orphans for minutes.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
import sys
import threading
import time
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


def max_workers() -> int:
    """Cap on local worker processes: 4 per CPU, at least 16 (more only thrash the machine)."""
    return max(16, 4 * default_workers())


def _check_workers(workers: int) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(
            f"--workers={workers!r}: the number of worker processes must be an integer >= 1 "
            f"(this machine has {default_workers()} CPUs; 1 runs in this process)."
        )
    if workers > max_workers():
        raise ConfigError(
            f"--workers={workers}: at most {max_workers()} local worker processes (4 per CPU; "
            f"this machine has {default_workers()} CPUs); use --scheduler for a cluster."
        )
    return workers


def check_scheduler_address(address: str) -> str:
    """Check that ``address`` looks like a Dask scheduler address (``[tcp://]host:port``).

    Raises
    ------
    ConfigError
        Naming the address and the expected form.
    """
    from urllib.parse import urlsplit

    text = str(address).strip()
    scheme = text.split("://", 1)[0] if "://" in text else "tcp"
    if scheme not in ("tcp", "tls", "ws", "wss"):
        return text  # inproc://, ucx://, ...: distributed checks those (errors caught on connect)
    parts = urlsplit(text if "://" in text else "tcp://" + text)
    try:
        port = parts.port
    except ValueError:
        port = None
    if not parts.hostname or port is None:
        raise ConfigError(
            f"--scheduler {address!r} is not a Dask scheduler address; expected "
            "[tcp://]HOST:PORT, e.g. tcp://127.0.0.1:8786 (as printed by `dask scheduler`)."
        )
    return text


#: How often a worker's watchdog checks that its parent is alive [s].
WATCHDOG_PERIOD_S = 0.5


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: make this process exit when ``parent_pid`` (the sweep) dies.

    Linux: ``PR_SET_PDEATHSIG`` = SIGKILL through libc's ``prctl`` (the signal comes when the
    thread that forked this process ends; pools start their workers from the sweep's main
    thread). Everywhere: a daemon thread polls ``os.getppid()`` and calls ``os._exit`` once it
    differs from ``parent_pid``.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            pr_set_pdeathsig = 1
            libc.prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(WATCHDOG_PERIOD_S)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="locopower-parent-watchdog", daemon=True).start()


def process_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A process pool whose workers die with this process (see :func:`_die_with_parent`)."""
    return cf.ProcessPoolExecutor(
        max_workers=workers, initializer=_die_with_parent, initargs=(os.getpid(),)
    )


def check_executor_options(*, workers: int | None, scheduler: str | None) -> None:
    """Check a worker count and scheduler address before any work starts (see
    :func:`open_executor` for their meaning)."""
    if workers is not None:
        _check_workers(workers)
    if scheduler is not None:
        check_scheduler_address(scheduler)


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
        with dask_executor(check_scheduler_address(scheduler)) as ex:
            yield ex
        return
    n = default_workers() if workers is None else _check_workers(workers)
    if n == 1:
        with SerialExecutor() as ex:
            yield ex
        return
    pool = process_pool(n)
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
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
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
