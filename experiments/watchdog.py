"""Time limits: the one mechanism that stops a trial, or a timed run, past its wall-clock limit.

Two ways to stop a run, one rule (a wall-clock limit, recorded as a hang):

* **In this process** (:func:`time_limit`): an alarm (``SIGALRM``) raises
  :class:`TrialTimeout` in the main thread. Used for the trials of a serial
  run (``--workers 1``) and for the benchmark's timed planner calls
  (:mod:`experiments.bench.runs`). An alarm that lands in a garbage-collector
  callback or a finalizer is swallowed by Python; while a limit is armed such a
  swallowed :class:`TrialTimeout` re-arms the alarm 10 ms later, in ordinary
  code. Limits nest: an inner limit gives the outer one back its remaining
  time. :class:`TrialTimeout` is a ``BaseException``, so no ``except
  Exception`` in the library can take it for an error of its own.
* **From the parent** (:class:`ProcessPool`, :class:`DaskPool`): the parent
  hands one trial at a time to each worker and keeps the clock. A trial past
  its limit has its worker killed (``SIGKILL`` for a local process, a restart
  through its nanny for a Dask worker), whatever the worker is doing, even in
  C code that never returns to Python; a new worker takes its place. The
  runner (:func:`experiments.runner.run_trials`) records the trial as a hang.

Local worker processes die with their parent: on Linux the kernel kills them
when it dies (``PR_SET_PDEATHSIG``), elsewhere a thread of each worker exits
as soon as its parent is gone; a worker also exits when the parent closes its
pipe. So a ``SIGKILL`` of the parent leaves no orphan behind.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any

__all__ = [
    "DEFAULT_HANG_LIMIT",
    "MAX_HANG_LIMIT",
    "DaskPool",
    "Finished",
    "Pool",
    "ProcessPool",
    "TrialTimeout",
    "WorkerLost",
    "check_limit",
    "time_limit",
]

DEFAULT_HANG_LIMIT = 60.0
"""Seconds after which a trial of ``faults`` or ``reproduce`` is stopped as a hang."""
MAX_HANG_LIMIT = 1e6
"""The largest limit accepted (about 11.6 days; the alarm cannot take much more)."""


class TrialTimeout(BaseException):
    """A trial or a timed run went past its wall-clock limit."""


class WorkerLost(RuntimeError):
    """A worker ended without giving a trial's result (it died, or was lost by Dask)."""


def check_limit(seconds: float) -> float:
    """``seconds`` as a float if it is a usable limit: positive, finite, at most the maximum.

    Raises
    ------
    ValueError
        Otherwise (zero, negative, NaN, infinite, or above :data:`MAX_HANG_LIMIT`).
    """
    value = float(seconds)
    if not (math.isfinite(value) and 0.0 < value <= MAX_HANG_LIMIT):
        raise ValueError(
            f"a time limit must be a positive, finite number of seconds, "
            f"at most {MAX_HANG_LIMIT:g}; got {seconds!r}"
        )
    return value


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`TrialTimeout` in this (main) thread after ``seconds`` of wall clock.

    Raises
    ------
    ValueError
        For a limit that :func:`check_limit` refuses.
    RuntimeError
        Outside the main thread, or where there is no ``SIGALRM``: use a pool.
    """
    seconds = check_limit(seconds)
    if not hasattr(signal, "setitimer"):
        raise RuntimeError("a time limit in this process needs SIGALRM (POSIX)")
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("a time limit in this process works only in the main thread")
    outer, _ = signal.getitimer(signal.ITIMER_REAL)
    if outer and outer <= seconds:  # an enclosing limit fires first: it is in charge
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise TrialTimeout(f"no result after {seconds:g} s")

    def unraisable(u: Any) -> None:
        if isinstance(u.exc_value, TrialTimeout):  # swallowed in a gc callback or finalizer
            signal.setitimer(signal.ITIMER_REAL, 0.01)
            return
        old_hook(u)

    t0 = time.monotonic()
    old = signal.signal(signal.SIGALRM, handler)
    old_hook = sys.unraisablehook
    sys.unraisablehook = unraisable
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        sys.unraisablehook = old_hook
        if outer:  # give the enclosing limit its remaining time back
            signal.setitimer(signal.ITIMER_REAL, max(outer - (time.monotonic() - t0), 1e-3))


Finished = tuple[Any, Any, BaseException | None]
"""``(handle, result, error)`` of one finished task: exactly one of result and error is set."""

Task = Callable[[Any], Any]


# ---------------------------------------------------------------- local processes
def _die_with_parent(parent: int) -> None:
    """Make this process end when its parent does (see the module docstring)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()


def _worker_main(conn: Connection, task: Task, parent: int) -> None:
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            item = conn.recv()
        except (EOFError, OSError):  # the parent closed the pipe or died
            return
        if item is None:
            return
        try:
            msg: tuple[str, Any] = ("result", task(item))
        except Exception as e:
            msg = ("error", e)
        try:
            conn.send(msg)
        except (EOFError, OSError):
            return
        except Exception as e:  # the result or the exception does not pickle
            conn.send(("error", WorkerLost(f"cannot send back {type(e).__name__}: {e}")))


class _Worker:
    def __init__(self, ctx: Any, task: Task) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(
            target=_worker_main, args=(child, task, os.getpid()), daemon=True, name="trial-worker"
        )
        self.proc.start()
        child.close()
        self.busy: object | None = None

    def kill(self) -> None:
        with contextlib.suppress(OSError, ValueError):
            self.proc.kill()
        self.proc.join(5.0)
        self.conn.close()


class ProcessPool:
    """``workers`` local processes, each running one task at a time, supervised by the parent.

    Use it through :func:`experiments.runner.make_executor` and
    :func:`~experiments.runner.run_trials`, which start it with the trial
    function (:meth:`start`) and stop it at the end of the run.
    """

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"a pool needs at least one worker, got {workers}")
        self.workers = workers
        self._ctx = mp.get_context()
        self._task: Task | None = None
        self._pool: list[_Worker] = []

    @property
    def pids(self) -> list[int]:
        """The process ids of the running workers."""
        return [w.proc.pid for w in self._pool if w.proc.pid is not None]

    @contextlib.contextmanager
    def start(self, task: Task) -> Iterator[ProcessPool]:
        """Run ``task`` in the workers until the block ends; then stop them."""
        self._task = task
        self._pool = [_Worker(self._ctx, task) for _ in range(self.workers)]
        try:
            yield self
        finally:
            self._close()

    def _close(self) -> None:
        for w in self._pool:
            with contextlib.suppress(OSError, ValueError):
                w.conn.send(None)
        deadline = time.monotonic() + 2.0
        for w in self._pool:
            w.proc.join(max(deadline - time.monotonic(), 0.0))
            if w.proc.is_alive():
                w.kill()
            w.conn.close()
        self._pool = []

    def slots(self) -> int:
        """How many tasks can run now."""
        return sum(w.busy is None for w in self._pool)

    def submit(self, item: Any) -> object:
        """Hand ``item`` to an idle worker; return the task's handle."""
        worker = next(w for w in self._pool if w.busy is None)
        handle = object()
        worker.conn.send(item)
        worker.busy = handle
        return handle

    def wait(self, timeout: float | None) -> list[Finished]:
        """The tasks that finished within ``timeout`` seconds (at least one unless it ran out)."""
        busy = {w.conn: w for w in self._pool if w.busy is not None}
        sentinels = {w.proc.sentinel: w for w in busy.values()}
        ready = wait([*busy, *sentinels], timeout)
        out: list[Finished] = []
        seen: set[int] = set()
        for r in ready:
            w = busy[r] if isinstance(r, Connection) else sentinels[r]
            if id(w) in seen:
                continue
            seen.add(id(w))
            handle = w.busy
            try:
                kind, value = w.conn.recv() if w.conn.poll() else ("lost", None)
            except (EOFError, OSError):
                kind, value = "lost", None
            if kind == "lost":
                w.proc.join(1.0)
                error = WorkerLost(f"the worker process died (exit code {w.proc.exitcode})")
                self._replace(w)
                out.append((handle, None, error))
                continue
            w.busy = None
            out.append((handle, value, None) if kind == "result" else (handle, None, value))
        return out

    def stop(self, handle: object) -> None:
        """Kill the worker running ``handle`` and start another in its place."""
        for w in self._pool:
            if w.busy is handle:
                self._replace(w)
                return

    def _replace(self, w: _Worker) -> None:
        w.kill()
        assert self._task is not None
        self._pool[self._pool.index(w)] = _Worker(self._ctx, self._task)


# ---------------------------------------------------------------- Dask
class DaskPool:
    """The threads of a Dask cluster's workers, one task each, supervised by the parent.

    A task past its limit is cancelled and its worker restarted through its
    nanny (``Client.restart_workers``): a running Python thread cannot be
    stopped any other way. Without a nanny the restart fails; the worker's
    thread then stays busy and a warning says so.
    """

    def __init__(self, client: Any) -> None:
        self.client = client
        self._task: Task | None = None
        self._futures: dict[object, Any] = {}

    @contextlib.contextmanager
    def start(self, task: Task) -> Iterator[DaskPool]:
        """Run ``task`` on the cluster until the block ends; then cancel what is left."""
        self._task = task
        try:
            yield self
        finally:
            if self._futures:
                self.client.cancel(list(self._futures.values()))
            self._futures = {}

    def slots(self) -> int:
        """How many tasks can run now (the cluster's threads not running one of ours)."""
        threads: int = sum(self.client.nthreads().values())
        return max(threads - len(self._futures), 0)

    def submit(self, item: Any) -> object:
        """Submit ``item``; return the task's handle."""
        handle = object()
        key = f"trial-{uuid.uuid4().hex}"
        self._futures[handle] = self.client.submit(self._task, item, key=key, pure=False)
        return handle

    def wait(self, timeout: float | None) -> list[Finished]:
        """The tasks that finished within ``timeout`` seconds."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            done = [(h, f) for h, f in self._futures.items() if f.done()]
            if done or not self._futures:
                break
            left = 0.05 if deadline is None else min(0.05, deadline - time.monotonic())
            if left <= 0:
                break
            time.sleep(left)
        out: list[Finished] = []
        for h, f in done:
            del self._futures[h]
            try:
                out.append((h, f.result(), None))
            except Exception as e:  # the task raised, or the cluster lost it
                out.append((h, None, e))
        return out

    def stop(self, handle: object) -> None:
        """Cancel the task and restart the worker that runs it."""
        fut = self._futures.pop(handle, None)
        if fut is None:
            return
        processing = self.client.processing()
        workers = [w for w, keys in processing.items() if fut.key in keys]
        fut.cancel()
        if not workers:
            return
        try:
            self.client.restart_workers(workers, raise_for_error=True)
        except Exception as e:
            print(
                f"warning: could not restart the Dask worker {', '.join(workers)} of a trial "
                f"past its limit ({type(e).__name__}: {e}); its thread stays busy",
                file=sys.stderr,
            )


Pool = ProcessPool | DaskPool
"""What runs trials away from this process, watched by it."""
