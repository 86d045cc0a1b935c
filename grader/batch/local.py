"""Grading on this machine: one submission after another, or a pool of worker processes.

Each worker process holds a core of its own (when there are enough) and its own warm parent;
the pool grades the costliest kind of notebook first, so a batch ends on its cheapest ones.
Both strategies yield ``(submission, digest, result)`` as each result is ready, as
:func:`grader.batch.cluster.grade` does.

The batch's main thread never grades, in either: it only waits, on the pool or on this
process's grading thread. A terminal's Ctrl-C (Python raises it in the main thread only) then
always finds it waiting, and the grading is ended from outside (the pool's workers killed, or
this process's warm parents closed, so the kernel being graded dies with its sandbox). Grading
in the main thread let the interrupt land at any instruction of libraries not written for it:
once, inside a kernel's start, it left a ZeroMQ context waiting forever for a socket the
interrupt had kept from being closed.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import multiprocessing
import os
import queue
import signal
import threading
from collections import deque
from collections.abc import Iterator

from grader.batch import jobs
from grader.kernels import warm
from grader.options import Options
from grader.results import SubmissionResult
from grader.submissions import Submission


def grade_in_turn(todo: list[tuple[Submission, str]], names: dict[Submission, str], secret: bytes,
                  options: Options) -> Iterator[tuple[Submission, str, SubmissionResult]]:
    """Grade ``todo`` (submission, content hash) in this process, one after another, on its
    grading thread, while this thread waits for each result.

    The warm parent is this process's, started by the first notebook and kept for the next batch
    in the same process. Interrupted while it waits (Ctrl-C), this closes the warm parents, so
    the kernel being graded ends with its sandbox, and leaves the grading thread (a daemon) to
    end with the process.
    """
    for sub, digest in todo:
        done = _grading_thread().submit(jobs.grade_job, sub, names[sub], secret, options)
        try:
            result = done.result()
        except BaseException:  # Ctrl-C, or the batch stopped reading: what is being graded is not waited for
            warm.close_all()
            raise
        yield sub, digest, result


class _GradingThread:
    """One thread that runs what it is given, in turn: a daemon, so that one left grading by an
    interrupted batch does not hold the process's exit, and one for the process's life, so that
    its event loop (jupyter_core keeps one a thread) and the warm parent serve every batch."""

    def __init__(self):
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._serve, name="jgrade-grading", daemon=True).start()

    def submit(self, fn, *args) -> cf.Future:
        future: cf.Future = cf.Future()
        self._jobs.put((future, fn, args))
        return future

    def _serve(self) -> None:
        while True:
            future, fn, args = self._jobs.get()
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(fn(*args))
            except BaseException as exc:  # noqa: BLE001 - raised in the waiting thread
                future.set_exception(exc)


_grading_threads: dict[int, _GradingThread] = {}
_grading_lock = threading.Lock()


def _grading_thread() -> _GradingThread:
    """This process's grading thread (made on first use; a forked child makes its own)."""
    with _grading_lock:
        if os.getpid() not in _grading_threads:
            _grading_threads[os.getpid()] = _GradingThread()
        return _grading_threads[os.getpid()]


def grade_in_pool(todo: list[tuple[Submission, str]], names: dict[Submission, str], secret: bytes,
                  options: Options, workers: int) -> Iterator[tuple[Submission, str, SubmissionResult]]:
    """Grade ``todo`` (submission, content hash) in a pool of ``workers`` processes; yield each
    result as it completes.

    Each worker starts its warm parent at once, so its imports overlap the first planning. A
    worker that dies costs the submission it held (an infrastructure failure), not the batch.
    """
    if not todo:
        return
    size = min(workers, len(todo))
    order = _CostliestFirst(todo, names)
    running: dict[cf.Future, tuple[Submission, str]] = {}
    context = multiprocessing.get_context()
    taken = context.Value("i", 0)  # cores taken so far: the next worker to start takes the next one
    pool = cf.ProcessPoolExecutor(max_workers=size, mp_context=context, initializer=start_worker,
                                  initargs=(options, _cores_for(size, options), taken, os.getpid()))
    try:
        while order or running:
            while order and len(running) < 2 * size:  # one grading, one waiting, per worker
                sub, digest = order.pop()
                try:
                    running[pool.submit(jobs.timed_job, sub, names[sub], secret, options)] = (sub, digest)
                except cf.BrokenExecutor as exc:  # a worker died and took the pool with it
                    yield sub, digest, jobs.worker_failed(sub, names[sub], exc)
            if not running:
                continue
            finished, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                sub, digest = running.pop(fut)
                try:
                    result, seconds = fut.result()
                    order.took(names[sub], seconds)
                except Exception as exc:  # noqa: BLE001 - a worker that crashed grades nothing
                    result = jobs.worker_failed(sub, names[sub], exc)
                yield sub, digest, result
    except BaseException:  # Ctrl-C, or the batch stopped reading: end the workers now, not after their notebooks
        workers = list((pool._processes or {}).values())  # the executor's own map, alive until shutdown
        pool.shutdown(wait=False, cancel_futures=True)
        for process in workers:
            process.kill()  # its warm parent and kernels follow it (their tethers)
        raise
    pool.shutdown(wait=True)


class _CostliestFirst:
    """The order a pool grades in: one notebook of each kind first, to learn what each costs,
    then always one of the kind that has cost the most so far (a kind not measured yet counts
    as the costliest measured).

    A batch then ends on its cheapest notebooks, and the last worker to finish keeps the
    others waiting for the least time. (By student, a small class ended on its slowest
    notebook: at 2 students x 6 notebooks one of 2 workers waited 1.6 s of 7.)

    Examples
    --------
    >>> order = _CostliestFirst([("a1", ""), ("b1", ""), ("a2", ""), ("b2", "")], {"a1": "a", "a2": "a", "b1": "b", "b2": "b"})
    >>> order.pop(), order.pop()
    (('a1', ''), ('b1', ''))
    >>> order.took("a", 0.5); order.took("b", 2.0)
    >>> order.pop(), order.pop(), bool(order)
    (('b2', ''), ('a2', ''), False)
    """

    def __init__(self, todo: list, names: dict):
        self._left: dict[str, deque] = {}
        for sub, digest in todo:
            self._left.setdefault(names[sub], deque()).append((sub, digest))
        self._started: set[str] = set()
        self._seconds: dict[str, list[float]] = {}

    def __bool__(self) -> bool:
        return any(self._left.values())

    def pop(self):
        kinds = [kind for kind, left in self._left.items() if left]
        fresh = [kind for kind in kinds if kind not in self._started]
        if fresh:
            kind = fresh[0]
        else:
            means = {kind: sum(t) / len(t) for kind, t in self._seconds.items()}
            costliest = max(means.values(), default=0.0)
            kind = max(kinds, key=lambda k: (means.get(k, costliest), len(self._left[k])))
        self._started.add(kind)
        return self._left[kind].popleft()

    def took(self, kind: str, seconds: float) -> None:
        self._seconds.setdefault(kind, []).append(seconds)


def usable_cores() -> int:
    """The cores this process may run on (a container's or ``taskset``'s share, not the machine's):
    how many workers a batch starts by default."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity on this system
        return os.cpu_count() or 1


def die_with(parent: int) -> None:
    """End this process (SIGKILL) when the process ``parent`` ends, however it ends.

    A pool worker blocks on its queue forever once the batch that feeds it is killed (SIGKILL
    leaves no time to stop the pool), holding its warm parent; with this the kernel delivers the
    signal, and the worker's sandboxes follow it (their tethers, ``sandbox.tether``). Linux
    only; elsewhere nothing is done.
    """
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the batch ended before the signal was armed
        os._exit(1)


#: prctl(2)'s option: the signal this process gets when the thread that made it ends.
_PR_SET_PDEATHSIG = 1


def _cores_for(size: int, options: Options) -> list[int] | None:
    """The cores a pool of ``size`` workers is held to, one each, or ``None`` to leave them free:
    when pinning is off, not possible here, or there are fewer usable cores than workers.

    Held to one core, a worker and its kernel hand each message over on that core; free, a
    hand-over can wake a sleeping core or move a process away from its cache, and two free
    workers kept their cores less busy and spent more CPU per notebook (see BENCHMARKS.md).

    Examples
    --------
    >>> _cores_for(2, Options(pin_workers=False)) is None
    True
    >>> _cores_for(len(os.sched_getaffinity(0)) + 1, Options()) is None
    True
    """
    if not options.pin_workers or not hasattr(os, "sched_setaffinity"):
        return None
    usable = sorted(os.sched_getaffinity(0))
    return usable[:size] if len(usable) >= size else None


def start_worker(options: Options, cores: list[int] | None, taken, batch: int | None = None) -> None:
    """A pool worker's first step: die with the batch ``batch`` (its process id), take the next
    core (when held to one), then start the warm parent, which, and every kernel forked from
    it, inherits the core."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C is the batch's to handle (it ends us)
    if batch is not None:
        die_with(batch)
    if cores is not None:
        with taken.get_lock():
            k = taken.value
            taken.value += 1
        try:
            os.sched_setaffinity(0, {cores[k % len(cores)]})
        except OSError:  # the core went offline, or this system refuses: the worker stays free
            pass
    warm.prepare(options)
