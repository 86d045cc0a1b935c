"""Grading many submissions: find them, grade them in parallel, write every result exactly once.

A submission that cannot be graded is a result (with ``error`` set); the batch goes on. Results
reach the gradebook one transaction each as they complete, so an interrupted batch resumes on
the next run with everything already graded reused, unless ``force`` is set. Whatever the order
of hand-ins, reverts and regrades, every output says what the file handed in now earns: a
reused result becomes the latest again, and ``grades.csv`` and the feedback are written from the
gradebook's latest results of every student it holds. Where the grading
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

from exercises.catalog import EXERCISES

from grader import __version__, untrusted
from grader.batch import local
from grader.batch.progress import Progress
from grader.options import Options
from grader.outputs.feedback import write_feedback
from grader.outputs.gradebook import Gradebook, SecretMismatch, write_grades_csv, write_result
from grader.results import SubmissionResult, kernel_versions_changed
from grader.seeds import fingerprint, seed_label
from grader.submissions import SetAside, Submission, UsageError, choose, content_hash, discover, name_for


class Interrupted(KeyboardInterrupt):
    """The batch was stopped (Ctrl-C) after ``kept`` of its ``total`` submissions had results: those
    are in the gradebook, and grades.csv and the feedback are written from it; the same command
    again grades only the rest (unchanged files are reused). A ``KeyboardInterrupt`` still, for
    code that knows nothing of batches."""

    def __init__(self, kept: int, total: int):
        super().__init__(f"interrupted: {kept} of {total} submission(s) have their results kept "
                         f"(grades.csv and feedback written); run the same command again to grade the other "
                         f"{total - kept}")
        self.kept, self.total = kept, total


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
    #: This run's result of each submission graded (or reused), by the file it holds.
    results: dict[Submission, SubmissionResult] = field(default_factory=dict)
    #: Files handed in but graded nowhere (a second file of the same notebook), with why.
    set_aside: list[SetAside] = field(default_factory=list)
    #: Students of this run with no notebook at all.
    empty: list[str] = field(default_factory=list)
    #: Student -> the course's notebooks the gradebook holds no result of, for the students of
    #: this run who handed in something.
    missing: dict[str, list[str]] = field(default_factory=dict)
    #: How the kernel's versions differ from those a submission was graded with before
    #: (``results.kernel_versions_changed``) -> how many submissions were regraded so.
    kernel_changes: dict[str, int] = field(default_factory=dict)

    @property
    def not_graded(self) -> list[SubmissionResult]:
        """This run's results that are not grades (an unreadable file, a grader failure)."""
        return [r for r in self.results.values() if not r.graded]


def run(*, paths: list[Path], out: Path, secret: bytes, options: Options, student: str | None = None,
        progress=sys.stderr, found: tuple[list[Submission], list[str]] | None = None,
        set_aside: list[SetAside] = (), new_secret: bool = False, assigned: list[str] | None = None) -> Summary:
    """Grade everything in ``paths`` into ``out``; return a summary.

    ``found``, when given, is what to grade instead of what ``discover`` finds in ``paths``: the
    submissions and every student id (an nbgrader course's layout, say); ``set_aside`` are
    files the caller already decided not to grade, for the feedback and the summary. Of two
    files of one student that are the same notebook, one is graded (``submissions.choose``).
    ``assigned``, when given, are the notebooks ``grades.csv``'s totals count (those an nbgrader
    course released); every notebook of the course otherwise.

    Raises ``UsageError`` for bad paths, and for results drawn with another secret than
    ``secret`` (unless ``new_secret``), before anything is written.
    """
    found = found or discover(paths, student)
    out = Path(out)
    check_secret(out, secret, options, new_secret=new_secret)
    out.mkdir(parents=True, exist_ok=True)
    with _only_grader(out):
        return _run(found=found, out=out, secret=secret, options=options, progress=progress,
                    set_aside=list(set_aside), new_secret=new_secret, assigned=assigned)


def gradebook_path(out: Path, options: Options) -> Path:
    """The gradebook a batch into ``out`` keeps its results in."""
    return Path(options.gradebook or Path(out) / "gradebook.sqlite")


def check_secret(out: Path, secret: bytes, options: Options, *, new_secret: bool = False) -> None:
    """``UsageError`` when the gradebook of ``out`` holds results drawn with another secret.

    Reads only a gradebook that is already there (creating nothing), so a command can check it
    before it starts anything slow.
    """
    path = gradebook_path(out, options)
    if not path.exists():
        return
    book = Gradebook(path)
    try:
        book.hold_secret(fingerprint(secret), new_secret=new_secret,
                         matches_results=lambda r: r.seed == seed_label(secret, r.student, r.notebook, r.attempt))
    except SecretMismatch as exc:
        raise UsageError(f"{path}: {exc}; grading with it would draw other hidden cases for every student. Give "
                         "the secret these were graded with (--secret-file), or add --new-secret to regrade "
                         "everyone on a new one") from None
    finally:
        book.close()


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


def _run(*, found, out, secret, options, progress, set_aside, new_secret, assigned=None) -> Summary:
    subs, students = found
    # a student id that would land on the grader's own files (grades.csv, the gradebook) is refused
    refused = {who: why for who in students if (why := untrusted.clashing_id(who))}
    subs = [sub for sub in subs if sub.student not in refused]
    students = [who for who in students if who not in refused]
    book = Gradebook(gradebook_path(out, options))
    book.hold_secret(fingerprint(secret), new_secret=new_secret, matches_results=lambda r: True)
    book.note_students(students)
    started = time.time()
    names = {sub: name_for(sub.path) for sub in subs}  # what each result file will be called
    subs, doubles = choose(subs, names)
    set_aside = [*set_aside, *doubles]
    results: dict[Submission, SubmissionResult] = {}
    todo: list[tuple[Submission, str]] = []
    for sub in subs:
        digest = content_hash(sub.path, options.max_notebook_bytes)
        name = names[sub]
        cached = None if options.force else book.lookup(sub.student, name, digest, __version__,
                                                           seed_label(secret, sub.student, name, options.attempt))
        if cached is not None and cached.run is not None and not cached.run.every_cell_ran:
            cached = None  # an earlier grader left cells out: not a grade of record
        if cached is not None:
            book.reuse(cached, digest)  # the file handed in now is this one, whatever was graded since
            write_result(out, cached)
            results[sub] = cached
        else:
            todo.append((sub, digest))
    reused = len(results)
    before = {(r.student, r.notebook): r for r in book.latest()} if todo else {}
    kernel_changes: Counter = Counter()
    bar = Progress(len(subs), reused, progress)
    interrupted = False
    try:
        for sub, digest, result in _strategy(todo, names, secret, options):
            if change := kernel_versions_changed(before.get((result.student, result.notebook)), result):
                kernel_changes[change] += 1
            book.store(result, digest)  # a grader failure too: never reused, but no earlier grade shows
            write_result(out, result)
            results[sub] = result
            bar.step(result)
    except KeyboardInterrupt:
        interrupted = True  # what is graded is kept and written below; then the caller is told
    finally:
        bar.close()
        latest = book.latest()
        everyone = book.students()
        write_grades_csv(out, everyone, latest, assigned=assigned)  # the whole gradebook, whoever this run graded
        mine = {r.student: [] for r in latest}
        for r in latest:
            mine[r.student].append(r)
        book.keep_set_aside({sub.path.parent for sub in subs} | {x.path.parent for x in set_aside}, set_aside)
        for who in set(students):
            write_feedback(out, who, mine.get(who, []), set_aside=book.set_aside(who))
        book.close()
    if interrupted:
        raise Interrupted(len(results), len(subs))
    graded = {s.student for s in subs} | {x.student for x in set_aside}
    held = {(r.student, r.notebook) for r in latest}  # a file that could not be graded was handed in all the same
    missing = {who: [n for n in EXERCISES if (who, n) not in held] for who in sorted(graded)}
    return _summary(list(results.values()), students, reused, sum(r.infrastructure for r in results.values()),
                    len(todo), time.time() - started, sorted(refused.items()), results=results,
                    set_aside=set_aside, empty=sorted(set(students) - graded),
                    missing={who: nbs for who, nbs in missing.items() if nbs}, kernel_changes=dict(kernel_changes))


def _strategy(todo, names, secret, options: Options):
    """Where the submissions are graded: a Dask cluster, this process (its grading thread), or a
    pool of workers; the main thread only waits, so a Ctrl-C finds it waiting (:mod:`grader.batch.local`)."""
    workers = options.workers or local.usable_cores()
    if options.scheduler and todo:  # a Dask cluster's workers grade; results come back here
        from grader.batch import cluster

        return cluster.grade(todo, names, secret, options)
    if workers == 1 or len(todo) <= 1:
        return local.grade_in_turn(todo, names, secret, options)
    return local.grade_in_pool(todo, names, secret, options, workers)


def _summary(done: list[SubmissionResult], students, reused, infrastructure, graded, seconds,
             refused_ids, **found) -> Summary:
    per_nb: dict[str, list[float]] = {}
    mistakes: Counter = Counter()
    for r in done:
        if r.graded:
            per_nb.setdefault(r.notebook, []).append(r.score / r.max_score if r.max_score else 0)
        for t in r.tasks:
            for name, count in t.feedback.mistakes.items():
                mistakes[f"{t.name}: {name}"] += 1
    return Summary(
        students=len(set(students)), submissions=len(done), graded_now=graded, reused=reused,
        failed_to_grade=sum(not r.graded for r in done), infrastructure_failures=infrastructure,
        mean_per_notebook={k: round(sum(v) / len(v), 4) for k, v in sorted(per_nb.items())},
        common_mistakes=mistakes.most_common(5), seconds=round(seconds, 1), refused_ids=refused_ids, **found)
