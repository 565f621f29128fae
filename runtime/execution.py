"""Running many independent tasks: in this process, on local processes, or on a Dask cluster.

`bnc sweep` and `bnc experiment` both turn their work into *tasks* — one episode each,
independent of one another — and hand them to an `Executor`, which runs them wherever
it was told to and yields each `Outcome` as soon as that task finishes, in whatever
order they finish.  The callers write results as they stream in, so an interrupted run
keeps everything that finished.

Three executors, one interface:

* `ProcessExecutor` (the default, ``--workers W``): a pool of W local processes.  Needs
  nothing set up.  When a worker process dies (killed, out of memory) the pool is
  rebuilt and the tasks that were running are run again, one at a time, so that a task
  that kills its worker every time is found and reported instead of looping.
* `DaskExecutor` (``--scheduler tcp://HOST:PORT``): the same tasks submitted to a running
  Dask distributed scheduler, so a sweep can use the workers of many machines.  Dask
  itself reruns the tasks of a worker that dies; losing the scheduler ends the run with
  an `ExecutionError` (the caller keeps what finished).
* `InlineExecutor` (``--workers 0``): in this process, one after the other; for
  debugging (a breakpoint works) and for reference runs in tests.

Determinism.  A task's result must depend on its arguments only — never on which worker
ran it, in which order or next to what — so its randomness comes from a seed that is part
of its arguments, derived from the run's seed and the task's position by `task_seed`.
Then the same seed gives the same results on any number of workers or machines, and a
resumed run gives what an uninterrupted one would have.

A task that raises is an `Outcome` with ``error`` set (one line, exception type first),
not an exception out of `Executor.run`: one bad setting must not cost the other results.

The function a task runs must be importable by name on the workers (a module-level
function of an installed module, e.g. ``runtime.sweep.run_task``).  Every call receives a
``shared`` value first — what all tasks have in common (the checked network, the world's
name, ...) — which is sent to each local worker once, and to Dask with every task.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import io
import multiprocessing
import os
import re
import signal
import threading
import time
from abc import ABC, abstractmethod
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

DEFAULT_CONNECT_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler to answer and to have at least one worker."""

MAX_TASK_LOSSES = 3
"""How often `DaskExecutor` resubmits a task the cluster lost (not failed) before it
reports it; a task's own exception is reported at once."""

MAX_TASK_DEATHS = 2
"""A task that kills its local worker this often while running alone is reported as
failed (`ProcessExecutor`; Dask has its own ``allowed-failures``)."""

_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


class ExecutionError(Exception):
    """An executor cannot be set up (bad or unreachable scheduler address); one line."""


@dataclass(frozen=True)
class Task:
    """One unit of work: ``function(shared, *args)`` on some worker.

    ``key`` names the task uniquely and stably (it is the Dask key, so two clients that
    submit the same task share its result); ``args`` must be picklable.
    """

    key: str
    args: tuple


@dataclass(frozen=True)
class Outcome:
    """A finished task: its ``value``, or the one-line ``error`` it failed with."""

    task: Task
    value: Any = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def task_seed(seed: int, *path: int) -> int:
    """A seed for the task at ``path`` (e.g. ``trial``) of a run seeded ``seed``.

    numpy's `SeedSequence` mixes the numbers with a hash that is the same on every
    platform and numpy version, so the seed of a task does not depend on where or when it
    runs, and neighbouring seeds (0, 1, 2 ...) give unrelated task seeds.  The result fits
    in 31 bits, so it can be passed to ``bnc run --seed`` to replay the task.
    """
    if seed < 0 or any(p < 0 for p in path):
        raise ValueError("seeds and task positions must be non-negative")
    return int(np.random.SeedSequence([seed, *path]).generate_state(1, np.uint32)[0] >> 1)


def describe_error(exc: BaseException) -> str:
    """``"TypeName: first line of the message"``, at most 300 characters."""
    text = str(exc).strip().splitlines()
    line = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
    return line if len(line) <= 300 else line[:297] + "..."


class Executor(ABC):
    """Runs tasks and yields their outcomes as they finish (see the module docstring)."""

    description: str = ""
    """How the tasks run, for messages: ``"2 local processes"``, ``"Dask at tcp://..."``."""

    @abstractmethod
    def run(self, function: Callable[..., Any], shared: Any, tasks: Iterable[Task]) -> Iterator[Outcome]:
        """Yield one `Outcome` per task, in the order they finish.

        Closing the iterator early (``break``, an exception such as KeyboardInterrupt in
        the consumer) cancels the tasks that have not finished.
        """

    def close(self) -> None:
        """Release the workers or the connection."""

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class InlineExecutor(Executor):
    """Tasks in this process, one after the other, in the order given."""

    description = "this process"

    def run(self, function, shared, tasks):
        for task in tasks:
            try:
                yield Outcome(task, function(shared, *task.args))
            except Exception as exc:  # a failed task is an outcome, not the end of the run
                yield Outcome(task, error=describe_error(exc))


# --- local processes ---------------------------------------------------------------------

_worker_shared: Any = None

OWNER_POLL_SECONDS = 0.5
"""How often a worker checks that the process that started the pool is still alive."""

_PR_SET_PDEATHSIG = 1


def _init_worker(shared: Any, owner: int) -> None:
    """Runs once in each pool process: keep ``shared``; leave Ctrl-C to the parent (which
    cancels the run cleanly) instead of printing a traceback per worker; and end when the
    pool's owner (the `bnc` process, pid ``owner``) ends, however it ends."""
    global _worker_shared
    _worker_shared = shared
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _end_with(owner)


def _end_with(owner: int) -> None:
    """Make this process exit when process ``owner`` is gone.

    A worker's parent is the forkserver, not `bnc`, and nothing else would stop a worker
    whose `bnc` was killed (SIGKILL leaves no chance to clean up): it would run its tasks,
    orphaned, to the end.  On Linux the kernel signals the worker when its parent (the
    forkserver, which exits with its owner) dies; everywhere a daemon thread also polls
    the owner and exits the worker a moment after it disappears.
    """
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):   # not Linux: the thread below does it alone
        pass

    def watch() -> None:
        while _alive(owner):
            time.sleep(OWNER_POLL_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="bndsl-owner-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:            # alive, owned by someone else (a reused pid)
        return True
    return True


def _call_in_worker(function: Callable[..., Any], args: tuple) -> Any:
    return function(_worker_shared, *args)


class ProcessExecutor(Executor):
    """A pool of ``workers`` local processes (see the module docstring).

    Processes come from a *forkserver*: forking the caller directly would copy whatever
    threads it runs (a Dask client's event loop, a progress bar's monitor) in an unknown
    state, and spawning a fresh interpreter per worker costs more start-up.  The server
    imports the task function's module and ``preload`` (e.g. the world's module) once, and
    every worker forked from it starts with them loaded.  At most a few tasks per worker
    are in flight, so cancelling is quick and memory stays flat however many tasks there are.
    """

    def __init__(self, workers: int, preload: Sequence[str] = ()):
        if workers < 1:
            raise ValueError("a process pool needs at least one worker")
        self.workers = workers
        self.preload = tuple(preload)
        self.description = f"{workers} local process{'es' if workers > 1 else ''}"
        self.restarts = 0
        self._pool: cf.ProcessPoolExecutor | None = None

    def _start(self, function: Callable[..., Any], shared: Any) -> cf.ProcessPoolExecutor:
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload([function.__module__, *self.preload])
        return cf.ProcessPoolExecutor(self.workers, mp_context=context, initializer=_init_worker,
                                      initargs=(shared, os.getpid()))

    def worker_pids(self) -> list[int]:
        """The process ids of the current workers (tests kill one to check recovery)."""
        processes = getattr(self._pool, "_processes", None) or {}
        return sorted(processes)

    def run(self, function, shared, tasks):
        pending: deque[Task] = deque(tasks)
        suspects: deque[Task] = deque()    # in flight when a worker died: each reruns alone
        deaths: dict[str, int] = {}        # key -> pools it broke while running alone
        window = 4 * self.workers
        running: dict[cf.Future, Task] = {}
        alone = False                      # is `running` one suspect on its own?
        self._pool = self._start(function, shared)
        try:
            while pending or suspects or running:
                if suspects and not running:
                    queue, limit, alone = suspects, 1, True
                elif not suspects:
                    queue, limit, alone = pending, window, False
                else:
                    queue, limit = pending, 0          # let the running tasks drain first
                while queue and len(running) < limit:
                    task = queue.popleft()
                    try:
                        running[self._pool.submit(_call_in_worker, function, task.args)] = task
                    except cf.process.BrokenProcessPool:
                        queue.appendleft(task)
                        break
                done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED) if running else (set(), None)
                lost: list[Task] = []
                for future in done:
                    task = running.pop(future)
                    try:
                        value = future.result()
                    except cf.process.BrokenProcessPool:
                        lost.append(task)
                        continue
                    except Exception as exc:
                        yield Outcome(task, error=describe_error(exc))
                        continue
                    yield Outcome(task, value)
                if lost or self._pool_is_broken():
                    # A worker died, and every task in flight died with the pool.  Which one
                    # killed it is known only when it ran alone: it gets a second chance, then
                    # fails; the others (or a worker killed from outside) are simply rerun.
                    lost.extend(running.values())
                    running.clear()
                    self._pool.shutdown(wait=False, cancel_futures=True)
                    self.restarts += 1
                    if alone and len(lost) == 1:
                        task = lost[0]
                        deaths[task.key] = deaths.get(task.key, 0) + 1
                        if deaths[task.key] >= MAX_TASK_DEATHS:
                            yield Outcome(task, error=f"WorkerDied: its worker process died each of the "
                                                      f"{MAX_TASK_DEATHS} times it ran alone")
                        else:
                            suspects.appendleft(task)
                    else:
                        suspects.extend(lost)
                    self._pool = self._start(function, shared)
        finally:
            self._stop()

    def _pool_is_broken(self) -> bool:
        return bool(getattr(self._pool, "_broken", False))

    def _stop(self) -> None:
        """Cancel what has not started and end the workers now (not after their tasks)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        processes = list((getattr(pool, "_processes", None) or {}).values())
        manager = getattr(pool, "_executor_manager_thread", None)
        # Terminated workers make the pool's manager thread tear the pool down as broken;
        # its queue feeder thread may then write the shutdown sentinels into a pipe that is
        # already closed, and CPython prints that error's traceback from the feeder thread
        # (gh-94777).  It is noise about a pool we are discarding on purpose, so stderr is
        # held back until the manager thread (which joins the feeder) has finished.
        with contextlib.redirect_stderr(io.StringIO()):
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                if process.is_alive():
                    process.terminate()
            for process in processes:
                process.join(timeout=5)
            if manager is not None:
                manager.join(timeout=10)

    def close(self) -> None:
        self._stop()


# --- Dask ----------------------------------------------------------------------------------


def check_scheduler_address(address: str) -> str:
    """``address`` if it looks like ``tcp://HOST:PORT`` (or ``tls://``), else ExecutionError."""
    match = _ADDRESS.match(address)
    if match is None or not 0 < int(match.group(3)) < 65536:
        raise ExecutionError(f"--scheduler: expected tcp://HOST:PORT, got `{address}`")
    return address


class DaskExecutor(Executor):
    """Tasks submitted to the Dask distributed scheduler at ``address``.

    The connection is made (and checked to have workers) here, so that an unreachable
    scheduler is reported before the caller creates any output.  Up to a few tasks per
    worker thread are submitted at a time and the rest as those finish: the scheduler
    never holds a huge graph, and cancelling leaves little behind.  When a worker dies,
    Dask reruns its tasks elsewhere; a task that has killed several workers comes back as
    a ``KilledWorker`` error outcome.
    """

    def __init__(self, address: str, connect_timeout: float = DEFAULT_CONNECT_TIMEOUT,
                 requires: Sequence[str] = ()):
        check_scheduler_address(address)
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - a dependency of the package
            raise ExecutionError(f"--scheduler needs dask[distributed]: {exc}") from None
        self.address = address
        self.connect_timeout = connect_timeout
        self.description = f"the Dask scheduler at {address}"
        try:
            self.client = Client(address, timeout=connect_timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ExecutionError(f"cannot reach the Dask scheduler at {address}: {describe_error(exc)}") from None
        try:
            self.client.wait_for_workers(1, timeout=connect_timeout)
        except (OSError, TimeoutError):
            self.client.close()
            raise ExecutionError(f"the Dask scheduler at {address} has no workers "
                                 f"(start some with `dask worker {address}`)") from None
        if requires:
            self._check_workers(requires)

    def _check_workers(self, modules: Sequence[str]) -> None:
        """ExecutionError unless every worker can import ``modules`` — a worker without
        bndsl installed would otherwise fail every task it is given, one by one."""
        answers = self.client.run(_import_problem, *modules, on_error="return")
        for worker, answer in sorted(answers.items()):
            if isinstance(answer, BaseException):
                answer = describe_error(answer)
            if answer is not None:
                self.client.close()
                raise ExecutionError(f"the Dask worker {worker} cannot run bndsl tasks ({answer}); install this "
                                     f"bndsl on every worker machine")

    def _window(self) -> int:
        threads = sum(self.client.nthreads().values())
        return max(16, 4 * threads)

    def run(self, function, shared, tasks):
        from distributed import as_completed

        pending: deque[Task] = deque(tasks)
        window = self._window()
        running: dict[str, tuple[Task, Any]] = {}
        losses: dict[str, int] = {}
        stream = as_completed([], loop=self.client.loop, with_results=False)
        try:
            while pending or running:
                self._wait_until_connected()
                while pending and len(running) < window:
                    task = pending.popleft()
                    try:
                        future = self.client.submit(function, shared, *task.args, key=task.key, pure=False)
                    except Exception as exc:      # the client closed under us
                        raise self._lost(exc) from None
                    running[future.key] = (task, future)
                    stream.add(future)
                future = next(stream, None)
                if future is None:
                    continue
                task, _ = running.pop(future.key)
                outcome = self._outcome(task, future)
                future.release()
                if outcome is not None:
                    yield outcome
                    continue
                losses[task.key] = losses.get(task.key, 0) + 1   # lost with the connection: again
                if losses[task.key] > MAX_TASK_LOSSES:
                    yield Outcome(task, error=f"TaskLost: the cluster lost it {MAX_TASK_LOSSES + 1} times")
                else:
                    pending.appendleft(task)
        finally:
            if running and self.client.status == "running":
                try:
                    self.client.cancel([future for _, future in running.values()])
                except Exception:         # the connection went while we were leaving
                    pass

    @staticmethod
    def _outcome(task: Task, future: Any) -> Outcome | None:
        """The outcome of a finished future, or None when the cluster lost the task rather
        than ran it (cancelled by a scheduler that lost us, result unreachable)."""
        if future.status == "error":
            exc = future.exception()          # the task's own exception, sent back
            return Outcome(task, error=describe_error(exc) if exc else "task failed")
        if future.status != "finished":
            return None
        try:
            return Outcome(task, future.result())
        except Exception:
            return None

    def _wait_until_connected(self) -> None:
        """Ride out a reconnection to the scheduler; ExecutionError when it is gone."""
        deadline = time.monotonic() + self.connect_timeout
        while self.client.status != "running":
            if self.client.status in ("closing", "closed", "failed") or time.monotonic() > deadline:
                raise self._lost(None)
            time.sleep(0.1)

    def _lost(self, exc: BaseException | None) -> ExecutionError:
        reason = f": {describe_error(exc)}" if exc is not None else ""
        return ExecutionError(f"lost the connection to the Dask scheduler at {self.address}{reason}")

    def close(self) -> None:
        self.client.close()


def _import_problem(*modules: str) -> str | None:
    """Runs on a Dask worker: None when every module imports there, else the first error."""
    import importlib

    for name in modules:
        try:
            importlib.import_module(name)
        except Exception as exc:
            return describe_error(exc)
    return None


def open_executor(workers: int | None = None, scheduler: str | None = None,
                  connect_timeout: float = DEFAULT_CONNECT_TIMEOUT, requires: Sequence[str] = ()) -> Executor:
    """The executor for ``--workers W`` / ``--scheduler ADDRESS`` (not both).

    ``workers`` None means one process per CPU; 0 runs in this process.  ``requires``
    names the modules the tasks need (their function's, the world's): a Dask cluster is
    checked to import them on every worker, local workers start with them imported.
    Raises `ExecutionError` (one line) when the scheduler is malformed or unreachable, or
    has no workers, or workers that cannot run the tasks.
    """
    if scheduler is not None:
        if workers is not None:
            raise ExecutionError("--workers and --scheduler exclude each other (the cluster has its own workers)")
        return DaskExecutor(scheduler, connect_timeout, requires)
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 0:
        raise ExecutionError(f"--workers: expected 0 or more, got {workers}")
    return InlineExecutor() if workers == 0 else ProcessExecutor(workers, preload=requires)
