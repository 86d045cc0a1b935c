"""Grading many submissions: find them, grade them in parallel, write every result exactly once.

A submission that cannot be graded is a result (with ``error`` set); the batch goes on. Results
reach the gradebook one transaction each as they complete, so an interrupted batch resumes on
the next run with everything already graded reused, unless ``force`` is set. Where the grading
happens is a strategy: one after another, a pool of workers (:mod:`grader.batch.local`), or a
Dask cluster (:mod:`grader.batch.cluster`); each yields results as they come.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from grader import __version__, untrusted
from grader.batch import local
from grader.batch.progress import Progress
from grader.options import Options
from grader.outputs.feedback import write_feedback
from grader.outputs.gradebook import Gradebook, write_grades_csv, write_result
from grader.results import SubmissionResult
from grader.seeds import seed_label
from grader.submissions import Submission, UsageError, content_hash, discover, name_for


@dataclass(frozen=True)
class Summary:
    """What a batch did, for the command line's last lines."""

    students: int
    submissions: int
    graded_now: int
    reused: int
    failed_to_grade: int
    infrastructure_failures: int
    #: Notebook -> mean fraction of its points, over the students it was graded for.
    mean_per_notebook: dict[str, float]
    #: The five most common ``"task: mistake"`` with their counts.
    common_mistakes: list[tuple[str, int]]
    seconds: float
    #: Student folders not graded, with why (their name would land on the grader's own files).
    refused_ids: list[tuple[str, str]] = field(default_factory=list)


def run(*, paths: list[Path], out: Path, secret: bytes, options: Options, student: str | None = None,
        progress=sys.stderr, found: tuple[list[Submission], list[str]] | None = None) -> Summary:
    """Grade everything in ``paths`` into ``out``; return a summary.

    ``found``, when given, is what to grade instead of what ``discover`` finds in ``paths``: the
    submissions and every student id (an nbgrader course's layout, say).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with _only_grader(out):
        return _run(found=found or discover(paths, student), out=out, secret=secret, options=options,
                    progress=progress)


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


def _run(*, found, out, secret, options, progress) -> Summary:
    subs, students = found
    # a student id that would land on the grader's own files (grades.csv, the gradebook) is refused
    refused = {who: why for who in students if (why := untrusted.clashing_id(who))}
    subs = [sub for sub in subs if sub.student not in refused]
    students = [who for who in students if who not in refused]
    book = Gradebook(options.gradebook or out / "gradebook.sqlite")
    started = time.time()
    names = {sub: name_for(sub.path) for sub in subs}  # what each result file will be called
    done: list[SubmissionResult] = []
    todo: list[tuple[Submission, str]] = []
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
    bar = Progress(len(subs), reused, progress)
    try:
        for sub, digest, result in _strategy(todo, names, secret, options):
            if not result.infrastructure:  # the grader's own failures are regraded next run
                book.store(result, digest)
            write_result(out, result)
            done.append(result)
            bar.step(result)
    finally:
        bar.close()
        mine = _this_run(book.latest(), done, {(s.student, names[s]) for s in subs})
        write_grades_csv(out, students, mine)
        by_student: dict[str, list[SubmissionResult]] = {}
        for r in mine:
            by_student.setdefault(r.student, []).append(r)
        for who in set(students):
            write_feedback(out, who, by_student.get(who, []))
        book.close()
    return _summary(mine, students, reused, sum(r.infrastructure for r in done), len(todo),
                    time.time() - started, sorted(refused.items()))


def _strategy(todo, names, secret, options: Options):
    """Where the submissions are graded: a Dask cluster, this process, or a pool of workers."""
    workers = options.workers or local.usable_cores()
    if options.scheduler and todo:  # a Dask cluster's workers grade; results come back here
        from grader.batch import cluster

        return cluster.grade(todo, names, secret, options)
    if workers == 1 or len(todo) <= 1:
        return local.grade_in_turn(todo, names, secret, options)
    return local.grade_in_pool(todo, names, secret, options, workers)


def _this_run(latest: list[SubmissionResult], done: list[SubmissionResult],
              wanted: set[tuple[str, str]]) -> list[SubmissionResult]:
    """The gradebook's latest result of each submission of this run, and the results it does not
    hold (infrastructure failures), which still count for this run."""
    mine = [r for r in latest if (r.student, r.notebook) in wanted]
    stored = {(r.student, r.notebook) for r in mine}
    for extra in done:
        if (extra.student, extra.notebook) not in stored:
            mine.append(extra)
            stored.add((extra.student, extra.notebook))
    return mine


def _summary(results: list[SubmissionResult], students, reused, infrastructure, graded, seconds,
             refused_ids) -> Summary:
    per_nb: dict[str, list[float]] = {}
    mistakes: Counter = Counter()
    for r in results:
        if r.graded:
            per_nb.setdefault(r.notebook, []).append(r.score / r.max_score if r.max_score else 0)
        for t in r.tasks:
            for name, count in t.feedback.mistakes.items():
                mistakes[f"{t.name}: {name}"] += 1
    return Summary(
        students=len(set(students)), submissions=len(results), graded_now=graded, reused=reused,
        failed_to_grade=sum(not r.graded for r in results), infrastructure_failures=infrastructure,
        mean_per_notebook={k: round(sum(v) / len(v), 4) for k, v in sorted(per_nb.items())},
        common_mistakes=mistakes.most_common(5), seconds=round(seconds, 1), refused_ids=refused_ids)
