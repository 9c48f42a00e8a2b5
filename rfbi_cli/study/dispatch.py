"""Executors: run unit tasks in worker processes and yield their rows as they finish.

A name-to-class registry (:data:`EXECUTORS`), each with one method, ``run(tasks)``,
yielding ``(task, row)`` in completion order:

- ``process``: a local pool of worker processes, one task at a time each, so the
  dispatcher always knows which case a worker holds. A worker that dies (killed, out of
  memory) is replaced and its case retried once, then recorded as failed; a worker still
  busy well past the case's time limit is killed and its case recorded as ``timeout``
  (the solvers stop themselves at the limit; this is the backstop).
- ``dask``: a Dask ``distributed`` cluster: ``--scheduler tcp://HOST:PORT``, or a
  ``LocalCluster`` of ``jobs`` single-threaded worker processes. The scheduler reruns
  the tasks of a worker that dies; one that keeps killing workers ends as failed.

Results never depend on the executor or the number of workers: each task is solved by
the same code from the same inputs, alone, with one BLAS thread.

An executor knows nothing of what a worker needs ready: the caller passes a
``prepare`` hook (:func:`rfbi_cli.study.worker.prepare_worker`: the solver's compiled
kernels), run in every worker process before its first task.
"""

from __future__ import annotations

import collections
import multiprocessing as mp
import os
import re
import signal
import time
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import wait
from typing import ClassVar, Protocol

from ..errors import InputError
from .worker import UnitTask, failed_row, run_unit

Row = dict
#: A worker-preparation hook: run once in each worker process before its first task.
Prepare = Callable[[], None]


class ExecutorLost(Exception):
    """The executor can run nothing more (a Dask scheduler gone): the rows it yielded stand."""


class Executor(Protocol):
    name: ClassVar[str]

    def run(self, tasks: Iterable[UnitTask]) -> Iterator[tuple[UnitTask, Row]]: ...

    def close(self) -> None: ...


def _die_with_parent(parent: int) -> None:
    """End this worker when its parent process ends, however it ends (even by SIGKILL).

    A forked worker inherits the parent's ends of the other workers' pipes, so a pipe
    never reports the parent gone: on Linux the kernel sends SIGKILL when the parent
    dies (``PR_SET_PDEATHSIG``); everywhere a daemon thread also polls the parent's pid
    (which changes when the worker is re-parented) and ends the process.
    """
    import sys
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl
            pass
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="rfbi-parent-watch", daemon=True).start()


def _worker_main(conn, prepare: Prepare | None = None, parent: int | None = None) -> None:  # noqa: ANN001
    """A worker process: prepare, then receive a task, send back its row, until told to stop.

    Ctrl-C reaches the terminal's whole process group: a worker ignores SIGINT (the
    parent stops it, so no worker prints a traceback); SIGTERM and SIGHUP end it at once
    (their default, restored here: a forked worker inherits the parent's handlers).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)):
        if s is not None:
            signal.signal(s, signal.SIG_DFL)
    if parent is not None:
        _die_with_parent(parent)
    if prepare is not None:
        prepare()
    while True:
        try:
            task = conn.recv()
        except (EOFError, KeyboardInterrupt):
            return
        if task is None:
            return
        try:
            row = run_unit(task)
        except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent reports it
            return
        conn.send(row)


class _Worker:
    def __init__(self, ctx, prepare: Prepare | None = None):
        parent, child = ctx.Pipe()
        self.conn = parent
        self.proc = ctx.Process(target=_worker_main, args=(child, prepare, os.getpid()), daemon=True)
        self.proc.start()
        child.close()
        self.task: UnitTask | None = None
        self.started = 0.0

    def give(self, task: UnitTask) -> None:
        self.task = task
        self.started = time.monotonic()
        self.conn.send(task)

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.proc.kill()
        else:
            try:
                self.conn.send(None)
            except (BrokenPipeError, OSError):
                pass
        self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


class ProcessExecutor:
    """Local worker processes (``--executor process``, the default)."""

    name = "process"
    RETRIES = 1

    def __init__(self, jobs: int | None = None, scheduler: str | None = None, prepare: Prepare | None = None):
        if scheduler is not None:
            raise InputError("a scheduler address needs --executor dask", param="scheduler")
        self.jobs = jobs or os.cpu_count() or 1
        method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
        self.ctx = mp.get_context(method)
        self.prepare = prepare
        if method == "fork" and prepare is not None:
            prepare()  # done once here, inherited by every worker (where it is then cheap)
        self.workers: list[_Worker] = []

    def run(self, tasks: Iterable[UnitTask]) -> Iterator[tuple[UnitTask, Row]]:
        queue = collections.deque(tasks)
        attempts: dict[str, int] = collections.Counter()
        self.workers = [_Worker(self.ctx, self.prepare) for _ in range(min(self.jobs, max(len(queue), 1)))]
        try:
            while queue or any(w.task for w in self.workers):
                for w in self.workers:
                    if w.task is None and queue:
                        w.give(queue.popleft())
                busy = [w for w in self.workers if w.task is not None]
                ready = wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=0.5)
                for i, w in enumerate(self.workers):
                    if w.task is None:
                        continue
                    task = w.task
                    if w.conn in ready:
                        try:
                            row = w.conn.recv()
                        except (EOFError, OSError):
                            row = None
                        if row is not None:
                            w.task = None
                            if queue:  # its next task before the caller handles the row (writes a part...)
                                w.give(queue.popleft())
                            yield task, row
                            continue
                    if not w.proc.is_alive():
                        code = w.proc.exitcode
                        w.stop(kill=True)
                        self.workers[i] = _Worker(self.ctx, self.prepare)
                        attempts[task.unit_id] += 1
                        if attempts[task.unit_id] <= self.RETRIES:
                            queue.appendleft(task)
                        else:
                            yield task, failed_row("failed", f"the worker process died twice (exit code {code})")
                    elif time.monotonic() - w.started > 2 * task.time_limit + 10:
                        w.stop(kill=True)
                        self.workers[i] = _Worker(self.ctx, self.prepare)
                        yield task, failed_row("timeout", f"killed after {time.monotonic() - w.started:.0f} s "
                                               f"(time limit {task.time_limit:g} s)")
        finally:
            self.close()

    def close(self) -> None:
        for w in self.workers:
            w.stop(kill=w.task is not None)
        self.workers = []


#: The hooks already run in this process (a Dask worker's; see :func:`_run_prepared`).
_PREPARED: set = set()


def _run_prepared(task: UnitTask, prepare: Prepare | None) -> Row:
    """:func:`run_unit` in a Dask worker, after ``prepare`` if this process has not run it.

    (Run on first use rather than as a worker plugin, which a worker dying while it is
    registered would turn into a failed sweep.)
    """
    if prepare is not None and prepare not in _PREPARED:
        prepare()
        _PREPARED.add(prepare)
    return run_unit(task)


class DaskExecutor:
    """A Dask distributed cluster (``--executor dask [--scheduler tcp://HOST:PORT]``)."""

    name = "dask"

    def __init__(self, jobs: int | None = None, scheduler: str | None = None, prepare: Prepare | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - distributed is a dependency
            raise InputError("the dask executor needs the 'distributed' package", param="executor") from None
        self.cluster = None
        # the client logs a lost scheduler as tracebacks; the sweep reports it in one line
        self._quiet = _Quiet(("distributed.client", "distributed.comm", "distributed.batched"))
        try:
            if scheduler is None:
                self.cluster = LocalCluster(n_workers=jobs or os.cpu_count() or 1, threads_per_worker=1,
                                            processes=True, dashboard_address=None)
                self.client = Client(self.cluster)
            else:
                self.client = Client(scheduler, timeout=30)
        except (OSError, ValueError, TypeError) as exc:  # unreachable, or not an address ('notaurl')
            self._quiet.restore()
            raise InputError(f"cannot reach the Dask scheduler {scheduler!r} ({exc})", param="scheduler") from None
        self.prepare = prepare
        self.address = scheduler or "(local cluster)"
        self.window = 4 * max(1, len(self.client.scheduler_info().get("workers", {})) or (jobs or 2))

    def run(self, tasks: Iterable[UnitTask]) -> Iterator[tuple[UnitTask, Row]]:
        from distributed import as_completed

        it = iter(tasks)
        by_key: dict[str, UnitTask] = {}

        def submit(task: UnitTask):
            fut = self.client.submit(_run_prepared, task, self.prepare, key=f"rfbi-{task.unit_id}", pure=False, retries=1)
            by_key[fut.key] = task
            return fut

        try:
            first = [submit(t) for _, t in zip(range(self.window), it)]
            done = as_completed(first)
            for fut in done:
                task = by_key.pop(fut.key)
                if fut.status == "cancelled" or self._lost():
                    raise ExecutorLost(self._lost_message())
                try:
                    row = fut.result()
                except Exception as exc:  # a task that killed its workers (KilledWorker) and the like
                    # a comms error fetching the result is the cluster's connection, not the run (the
                    # client may not call itself closed yet): the executor is lost, no failed row
                    if self._lost() or type(exc).__name__ in _LOST_ERRORS:
                        raise ExecutorLost(self._lost_message()) from None
                    row = failed_row("failed", f"{type(exc).__name__}: {exc}")
                fut.release()
                yield task, row
                nxt = next(it, None)
                if nxt is not None:
                    done.add(submit(nxt))
        except ExecutorLost:
            raise
        except Exception as exc:  # the client closed under us (ClosedClientError, CancelledError, comms)
            if self._lost() or type(exc).__name__ in _LOST_ERRORS:
                raise ExecutorLost(self._lost_message()) from None
            raise

    def _lost(self) -> bool:
        """True when the client has lost its scheduler (closed or not running)."""
        return self.client.status not in ("running", "connecting", "newly-created")

    def _lost_message(self) -> str:
        return f"lost the Dask scheduler {self.address}"

    def close(self) -> None:
        try:
            self.client.close(timeout=5)
        except Exception:  # noqa: BLE001 - a client whose scheduler is gone may fail to close
            pass
        finally:
            if self.cluster is not None:
                self.cluster.close()
            self._quiet.restore()


class _Quiet:
    """Loggers held at CRITICAL until :meth:`restore`."""

    def __init__(self, names: Iterable[str]):
        import logging

        self.levels = {n: logging.getLogger(n).level for n in names}
        for n in self.levels:
            logging.getLogger(n).setLevel(logging.CRITICAL + 1)

    def restore(self) -> None:
        import logging

        for n, level in self.levels.items():
            logging.getLogger(n).setLevel(level)


#: Exceptions that mean the Dask client has lost its scheduler.
_LOST_ERRORS = ("ClosedClientError", "CancelledError", "CommClosedError", "StreamClosedError", "FutureCancelledError")

#: Name-to-class registry of executors.
EXECUTORS: dict[str, type] = {ProcessExecutor.name: ProcessExecutor, DaskExecutor.name: DaskExecutor}


#: A scheduler address: ``PROTOCOL://HOST:PORT`` (``tcp://10.0.0.5:8786``) or ``HOST:PORT``.
_ADDRESS = re.compile(r"^[a-z][a-z0-9+]*://[^\s/]+(:\d+)?$|^[^\s:/]+:\d+$")


def check_executor_options(name: str, jobs: int | None, scheduler: str | None) -> None:
    """Refuse a bad executor name, number of jobs or scheduler address (before any work:
    a sweep checks them even when nothing is left to run)."""
    if name not in EXECUTORS:
        raise InputError(f"expected one of {', '.join(EXECUTORS)}, got {name!r}", param="executor")
    if jobs is not None and jobs < 1:
        raise InputError(f"expected a number of jobs >= 1, got {jobs}", param="jobs")
    if scheduler is not None:
        if name != DaskExecutor.name:
            raise InputError("a scheduler address needs --executor dask", param="scheduler")
        if not _ADDRESS.match(scheduler):
            raise InputError(f"expected an address tcp://HOST:PORT, got {scheduler!r}", param="scheduler")


def make_executor(name: str, jobs: int | None, scheduler: str | None, prepare: Prepare | None = None) -> Executor:
    """The executor called ``name``; ``prepare`` runs in each of its workers first."""
    check_executor_options(name, jobs, scheduler)
    return EXECUTORS[name](jobs, scheduler, prepare)
