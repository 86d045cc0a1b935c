"""Grading many submissions: find them, grade them in parallel, write every result exactly once.

A submission that cannot be graded is a result (with ``error`` set); the batch goes on. Results
reach the gradebook one transaction each as they complete, so an interrupted batch resumes on
the next run with everything already graded reused, unless ``force`` is set.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import fcntl
import multiprocessing
import os
import socket
import sys
import time
from collections import Counter, deque
from dataclasses import dataclass
from pathlib import Path

from . import __version__, untrusted, warm
from .feedback import write_feedback
from .options import Options
from .pipeline import SubmissionError, content_hash, grade_notebook, identify, identify_by_name, load
from .results import Gradebook, write_grades_csv, write_result
from .seeds import seed_label


@dataclass(frozen=True)
class Submission:
    student: str
    path: Path


class UsageError(Exception):
    """The grader was asked for something it cannot do (bad paths, bad arguments)."""


def discover(paths: list[Path], student: str | None = None) -> tuple[list[Submission], list[str]]:
    """Submissions in ``paths``, and every student id seen (also those with no notebook at all).

    A path is a notebook (graded for ``student``, by default its folder's name), a folder of
    notebooks (one student's), or a folder of student folders (``<student>/<notebook>.ipynb``).
    Inside a folder no link is followed: a notebook, or a student's folder, that is a link (or a
    named pipe, a device, a folder named ``x.ipynb``) is still a submission, which ``load``
    refuses with the reason, so its student is told.
    """
    subs: list[Submission] = []
    students: list[str] = []
    for p in map(Path, paths):
        if not p.exists():
            raise UsageError(f"{p}: no such file or folder")
        if not p.is_dir():
            who = student or p.resolve().parent.name
            subs.append(Submission(who, p))
            students.append(who)
            continue
        children = sorted(c for c in p.iterdir() if not c.name.startswith("."))
        folders = [c for c in children if c.is_dir() and not c.name.endswith(".ipynb")]
        notebooks = [c for c in children if c.suffix == ".ipynb" and c not in folders]
        if folders:
            for folder in folders:
                students.append(folder.name)
                if folder.is_symlink():  # another student's folder, or anything else: not followed
                    subs.append(Submission(folder.name, folder))
                    continue
                files, others = untrusted.walk(folder)
                candidates = [f for f in files if f.suffix == ".ipynb"] + [o for o, _ in others if o.suffix == ".ipynb"]
                subs.extend(Submission(folder.name, nb) for nb in sorted(candidates))
        if notebooks and not folders:
            who = student or p.resolve().name
            students.append(who)
            subs.extend(Submission(who, nb) for nb in notebooks)
    return subs, students


def _grade_job(sub: Submission, name: str, secret: bytes, options: Options) -> dict:
    try:
        return grade_notebook(sub.path, sub.student, secret, options)
    except RuntimeError as exc:  # no kernel could run it: an infrastructure failure, not cached
        return _failed(sub, name, f"no kernel could run it: {exc}")
    except Exception as exc:  # noqa: BLE001 - whatever one submission does to the grader costs only that submission
        return _failed(sub, name, f"the grader failed on this submission ({type(exc).__name__}: {str(exc)[:200]})")


def _timed_job(sub: Submission, name: str, secret: bytes, options: Options) -> tuple[dict, float]:
    start = time.perf_counter()
    result = _grade_job(sub, name, secret, options)
    return result, time.perf_counter() - start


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


def _start_worker(options: Options, cores: list[int] | None, taken) -> None:
    """A pool worker's first step: take the next core (when held to one), then start the warm
    parent, which, and every kernel forked from it, inherits the core."""
    if cores is not None:
        with taken.get_lock():
            k = taken.value
            taken.value += 1
        try:
            os.sched_setaffinity(0, {cores[k % len(cores)]})
        except OSError:  # the core went offline, or this system refuses: the worker stays free
            pass
    warm.prepare(options)


def _worker_failed(sub: Submission, name: str, exc: BaseException) -> dict:
    return _failed(sub, name, f"the grader's worker failed on this submission: {type(exc).__name__}: {exc}")


def _failed(sub: Submission, name: str, error: str) -> dict:
    """The result of a submission the grader itself could not grade (not stored in the gradebook)."""
    return {"student": sub.student, "notebook": name, "score": 0.0, "max_score": _max_for(sub.path), "tasks": [],
            "error": error, "seed": None, "grader_version": __version__, "infrastructure": True}


def run(*, paths: list[Path], out: Path, secret: bytes, options: Options, student: str | None = None,
        progress=sys.stderr) -> dict:
    """Grade everything in ``paths`` into ``out``; return a summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with _only_grader(out):
        return _run(paths=paths, out=out, secret=secret, options=options, student=student, progress=progress)


@contextlib.contextmanager
def _only_grader(out: Path):
    """Hold ``out`` for this batch alone: a second ``jgrade grade`` on the same results folder
    (another terminal, a cron job) refuses at once and names the first."""
    lock = open(out / ".jgrade-grade.lock", "a+")  # noqa: SIM115 - held for the whole batch
    try:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.seek(0)
            holder = lock.read().strip() or "another process"
            raise UsageError(f"{out}: another jgrade grade is writing these results ({holder}); wait for it to "
                             "finish, or grade into another --out") from None
        lock.seek(0)
        lock.truncate()
        lock.write(f"pid {os.getpid()} on {socket.gethostname()}, started {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        lock.flush()
        yield
    finally:
        lock.close()


def _run(*, paths, out, secret, options, student, progress) -> dict:
    subs, students = discover(paths, student)
    # a student id that would land on the grader's own files (grades.csv, the gradebook) is refused
    refused = {who: why for who in students if (why := untrusted.clashing_id(who))}
    subs = [sub for sub in subs if sub.student not in refused]
    students = [who for who in students if who not in refused]
    book = Gradebook(options.gradebook or out / "gradebook.sqlite")
    workers = options.workers or usable_cores()
    started = time.time()
    done: list[dict] = []
    todo: list[tuple[Submission, str]] = []
    names = {sub: _name_for(sub.path) for sub in subs}  # what each result file will be called
    for sub in subs:
        digest = content_hash(sub.path, options.max_notebook_bytes)
        name = names[sub]
        cached = None if options.force else book.lookup(sub.student, name, digest, __version__,
                                                           seed_label(secret, sub.student, name, options.attempt))
        if cached is not None:
            write_result(out, cached)
            done.append(cached)
        else:
            todo.append((sub, digest))
    reused = len(done)
    bar = _Progress(len(subs), reused, progress)
    infrastructure = 0
    try:
        if options.scheduler and todo:  # a Dask cluster's workers grade; results come back here
            from . import cluster

            for sub, digest, result in cluster.grade(todo, names, secret, options):
                infrastructure += _finish(result, digest, book, out, done, bar)
        elif workers == 1 or len(todo) <= 1:
            for sub, digest in todo:
                result = _grade_job(sub, names[sub], secret, options)
                infrastructure += _finish(result, digest, book, out, done, bar)
        else:
            # each worker starts its warm parent at once, so its imports overlap the first planning
            size = min(workers, len(todo))
            order = _CostliestFirst(todo, names)
            running: dict[cf.Future, tuple[Submission, str]] = {}
            context = multiprocessing.get_context()
            taken = context.Value("i", 0)  # cores taken so far: the next worker to start takes the next one
            with cf.ProcessPoolExecutor(max_workers=size, mp_context=context, initializer=_start_worker,
                                        initargs=(options, _cores_for(size, options), taken)) as pool:
                while order or running:
                    while order and len(running) < 2 * size:  # one grading, one waiting, per worker
                        sub, digest = order.pop()
                        try:
                            running[pool.submit(_timed_job, sub, names[sub], secret, options)] = (sub, digest)
                        except cf.BrokenExecutor as exc:  # a worker died and took the pool with it
                            infrastructure += _finish(_worker_failed(sub, names[sub], exc), digest, book, out, done, bar)
                    finished, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
                    for fut in finished:
                        sub, digest = running.pop(fut)
                        try:
                            result, seconds = fut.result()
                            order.took(names[sub], seconds)
                        except Exception as exc:  # noqa: BLE001 - a worker that crashed grades nothing
                            result = _worker_failed(sub, names[sub], exc)
                        infrastructure += _finish(result, digest, book, out, done, bar)
    finally:
        bar.close()
        results = book.latest()
        wanted = {(s.student, names[s]) for s in subs}
        mine = [r for r in results if (r["student"], r["notebook"]) in wanted]
        for extra in done:  # results not cached (infrastructure failures) still count for this run
            if (extra["student"], extra["notebook"]) not in {(r["student"], r["notebook"]) for r in mine}:
                mine.append(extra)
        write_grades_csv(out, students, mine)
        by_student: dict[str, list[dict]] = {}
        for r in mine:
            by_student.setdefault(r["student"], []).append(r)
        for who in set(students):
            write_feedback(out, who, by_student.get(who, []))
        book.close()
    summary = _summary(mine, students, reused, infrastructure, len(todo), time.time() - started)
    summary["refused_ids"] = sorted(refused.items())
    return summary


def _finish(result: dict, digest: str, book: Gradebook, out: Path, done: list, bar) -> int:
    infra = bool(result.pop("infrastructure", False))
    result.pop("file", None)
    if not infra:
        book.store(result, digest)
    write_result(out, result)
    done.append(result)
    bar.step(result)
    return int(infra)


def _name_for(path: Path) -> str:
    """The result's name: the canonical notebook when recognised, else the file's stem."""
    try:
        return identify(load(path, Options()), path).name
    except SubmissionError:
        try:
            return identify_by_name(path).name
        except SubmissionError:
            return Path(path).stem
    except Exception:  # noqa: BLE001
        return Path(path).stem


def _max_for(path: Path) -> float:
    try:
        return identify_by_name(path).max_score
    except SubmissionError:
        return 0.0


def _summary(results, students, reused, infrastructure, graded, seconds) -> dict:
    failed = [r for r in results if r.get("error")]
    per_nb: dict[str, list[float]] = {}
    mistakes: Counter = Counter()
    for r in results:
        if not r.get("error"):
            per_nb.setdefault(r["notebook"], []).append(r["score"] / r["max_score"] if r["max_score"] else 0)
        for t in r.get("tasks", []):
            for name, count in t.get("feedback", {}).get("mistakes", {}).items():
                mistakes[f"{t['name']}: {name}"] += 1
    return {
        "students": len(set(students)),
        "submissions": len(results),
        "graded_now": graded,
        "reused": reused,
        "failed_to_grade": len(failed),
        "infrastructure_failures": infrastructure,
        "mean_per_notebook": {k: round(sum(v) / len(v), 4) for k, v in sorted(per_nb.items())},
        "common_mistakes": mistakes.most_common(5),
        "seconds": round(seconds, 1),
    }


class _Progress:
    def __init__(self, total: int, already: int, stream):
        self.total, self.count, self.stream = total, already, stream
        self.errors = 0
        self.start = time.time()
        self.fresh = 0
        self._draw("")

    def step(self, result: dict) -> None:
        self.count += 1
        self.fresh += 1
        self.errors += bool(result.get("error"))
        self._draw(f"{result['student']}/{result['notebook']}")

    def _draw(self, last: str) -> None:
        if self.stream is None:
            return
        elapsed = time.time() - self.start
        left = self.total - self.count
        eta = f"{int(elapsed / self.fresh * left)}s" if self.fresh else "?"
        width = 24
        filled = int(width * self.count / self.total) if self.total else width
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.count}/{self.total} graded"
                          f" · {self.errors} could not be graded · ETA {eta} {last[:40]:<40}")
        self.stream.flush()

    def close(self) -> None:
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()
