"""``jgrade similarity SUBMISSIONS --out DIR``: compare the class's code, pair by pair.

For every course notebook: each student's own code (:mod:`grader.similarity.code`), as a whole
and function by function, against every other student's and against the reference's (its
source in ``reference/`` and its ``jgrade solve`` answer cells). Each group (a notebook's
documents, or one function's) is compared in one worker process, the largest groups first.

What it costs, for S students and a notebook of F graded functions: S × (F + 1) documents
fingerprinted (a millisecond or so each), and S × (S - 1) / 2 × (F + 1) pairs compared (a tenth of
a millisecond or less each); pairs already in the gradebook are read back instead. The pairs
grow with the square of the class: a class of 300 on the six notebooks is about a million pairs,
a minute or two on two cores; ``jgrade bench --similarity`` measures it.

Writes, into DIR:

* ``similarity.html``: first the pairs of students across the course at or above the threshold
  (a pair's figure the mean of its notebooks'), each opening its notebooks side by side; then
  the pairs at or above the threshold per notebook and per function, most similar first, side
  by side with the shared code marked;
* ``similarity/pairs.csv``: every pair's course-wide figure and its figure in each notebook;
* ``similarity/<notebook>.csv``: every pair's figures for that notebook;

and keeps in the gradebook (``DIR/gradebook.sqlite`` unless ``gradebook`` is given) each
submission's code as read, the figures, the pieces most of the class shares and where the shown
pairs match: a rerun on unchanged files parses, fingerprints and compares nothing.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import gc
import sys
from collections import defaultdict
from dataclasses import dataclass, field, replace
from pathlib import Path

from exercises.names import NOTEBOOKS

from grader import submissions
from grader.layout import NOTEBOOKS_DIR
from grader.options import Options, SimilarityOptions
from grader.similarity import page
from grader.similarity.code import (WHOLE, Owner, StudentCode, boilerplate, clean, digest, reference_code,
                                    released_cells, student_code)
from grader.similarity.compare import (READING, GroupJob, GroupResult, Overlap, Reader, boilerplate_hashes,
                                      compare_group, part_at)
from grader.similarity.reference import kept_reference
from grader.similarity.store import SimilarityStore


@dataclass(frozen=True)
class NotCompared:
    """A submission left out, and why (it could not be read, or is not a course notebook)."""

    student: str
    file: str
    reason: str


@dataclass(frozen=True)
class Pair:
    """Two documents' overlap: a student's and another student's, or a student's and the reference's."""

    notebook: str
    function: str  # WHOLE for the notebook's whole code
    a: Owner
    b: Owner
    overlap: Overlap
    doc_a: str
    doc_b: str
    shown: bool

    @property
    def score(self) -> float:
        return self.overlap.score


@dataclass
class Findings:
    """Everything one run found: the inputs, the figures, what was left out."""

    options: SimilarityOptions
    codes: list[StudentCode]
    not_compared: list[NotCompared]
    results: dict[tuple[str, str], GroupResult]
    texts: dict[str, str]
    owners: dict[tuple[str, str], dict[str, list[Owner]]]
    computed: int
    reused: int

    _listed: dict = field(default_factory=dict, repr=False)
    bases: dict = field(default_factory=dict, repr=False)  # each group's basis in the gradebook
    kept: dict = field(default_factory=dict, repr=False)  # the documents as read in this process (Locator)

    def listed(self, notebook: str, function: str) -> list[Pair]:
        """The pairs of one group to list on the page (the threshold and ``min_chars`` met), most
        similar first; a pair of students or a student and a reference document each."""
        key = (notebook, function)
        if key in self._listed:
            return self._listed[key]
        result = self.results.get(key)
        found = []
        if result is not None:
            owners = self.owners[key]
            for a, b in result.listed:
                o = Overlap(1.0, 1.0) if a == b else result.overlaps[(a, b)]
                for oa in owners[a]:
                    for ob in owners[b]:
                        if oa == ob or (oa.is_reference and ob.is_reference) or (
                                not oa.is_reference and not ob.is_reference and oa.name == ob.name):
                            continue
                        if a == b and (oa.is_reference or (oa.name, oa.file) > (ob.name, ob.file)) and not ob.is_reference:
                            continue
                        x, y, ov, da, db = (oa, ob, o, a, b) if not oa.is_reference else (ob, oa, o.swapped(), b, a)
                        found.append(Pair(notebook, function, x, y, ov, da, db, True))
            found.sort(key=lambda p: (-p.score, p.b.is_reference, p.a.label, p.b.label))
        self._listed[key] = found
        return found

    def ranges(self, notebook: str, function: str, a: str, b: str) -> tuple[list, list] | None:
        """Where documents ``a`` and ``b`` of a group match, in each one's text, when the comparison
        located it (the pairs the page shows side by side), else ``None``."""
        result = self.results.get((notebook, function))
        if result is None:
            return None
        if a <= b:
            return result.ranges.get((a, b))
        found = result.ranges.get((b, a))
        return None if found is None else (found[1], found[0])

    def overlap(self, notebook: str, function: str, a: str, b: str) -> Overlap | None:
        """The overlap of documents ``a`` and ``b`` of a group (``Overlap(0, 0)`` for nothing in
        common), or ``None`` when the group has no such pair."""
        result = self.results.get((notebook, function))
        if result is None or a not in result.sizes or b not in result.sizes:
            return None
        if a == b:
            return Overlap(1.0, 1.0) if result.sizes[a] else Overlap(0.0, 0.0)
        if a < b:
            return result.overlaps.get((a, b), NOTHING)
        return result.overlaps.get((b, a), NOTHING).swapped()


NOTHING = Overlap(0.0, 0.0)


def main(*, paths: list[Path], out: Path, gradebook: Path | None = None,
         options: SimilarityOptions = SimilarityOptions(), stream=sys.stderr) -> int:
    """Compare the code of the submissions in ``paths``; write the page and the CSV files to ``out``
    (with Python's collector of reference cycles paused: :func:`collector_paused`)."""
    with collector_paused():
        return _main(paths=paths, out=out, gradebook=gradebook, options=options, stream=stream)


@contextlib.contextmanager
def collector_paused():
    """Python's collector of reference cycles paused, then as it was.

    A run makes millions of small objects (tokens, lines, tuples of figures) and no reference
    cycles (``tests/similarity`` checks that a run leaves none); the collector would go over every
    live object again and again all the same, a tenth of a small class's CPU. Memory is given back
    as without it: each object when nothing refers to it any more.

    Examples
    --------
    >>> import gc
    >>> with collector_paused():
    ...     gc.isenabled()
    False
    >>> gc.isenabled()
    True
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _main(*, paths: list[Path], out: Path, gradebook: Path | None, options: SimilarityOptions, stream) -> int:
    try:
        subs, _ = submissions.discover(list(paths))
    except submissions.UsageError as exc:
        print(f"jgrade similarity: {exc}", file=sys.stderr)
        return 2
    out = Path(out)
    store = SimilarityStore(Path(gradebook) if gradebook else out / "gradebook.sqlite")
    try:
        findings = find(subs, options, store, stream=stream)
        made_at = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z").strip()
        written = page.write(findings, out, made_at=made_at, source=", ".join(str(p) for p in paths))
        for (notebook, function), r in findings.results.items():  # what the page had to locate itself
            if r.located_late:
                store.store_matches(findings.bases[(notebook, function)], {ab: r.ranges[ab] for ab in r.located_late})
        store.set_latest(page.summary(findings, written["page"].relative_to(out).as_posix(), made_at))
    finally:
        store.close()
    shown = sum(len(findings.listed(nb, f)) for nb, f in findings.results)
    print(f"compared {len(findings.codes)} notebook(s) of {len({c.owner.name for c in findings.codes})} student(s): "
          f"{findings.computed} pair(s) compared, {findings.reused} reused from the gradebook; "
          f"{shown} above {options.threshold:.0%} shown in {written['page']}")
    return 0


def read_code(subs: list[submissions.Submission], options: SimilarityOptions) -> tuple[list[StudentCode], list[NotCompared]]:
    """Each submission's own code, or why it is not compared."""
    codes, left = [], []
    for sub in subs:
        try:
            nb = submissions.load_cells(sub.path, Options())
            exercise = submissions.notebook_of(nb, sub.path)
        except submissions.SubmissionError as exc:
            left.append(NotCompared(clean(sub.student), clean(sub.path.name), clean(str(exc))))
            continue
        try:
            codes.append(student_code(nb, exercise, Owner(clean(sub.student), clean(sub.path.name)), options))
        except Exception as exc:  # noqa: BLE001 - one submission's oddity never costs the class its run
            left.append(NotCompared(clean(sub.student), clean(sub.path.name),
                                    f"its code could not be read ({type(exc).__name__})"))
    return codes, left


#: Up to this many submissions, ``workers=0`` compares them in this process alone: starting the
#: workers and sending them the documents and back the figures costs more than the second core
#: saves (measured on two cores: a class of 30, 180 submissions, and of 60, 360, each took less
#: CPU and less wall time in one process than with two workers).
IN_PROCESS = 400


def find(subs: list[submissions.Submission], options: SimilarityOptions, store: SimilarityStore, *,
         stream=None) -> Findings:
    """Compare, reusing what ``store`` holds and keeping what is new there (in worker processes,
    one per core, unless ``options.workers`` says how many, or the class is small: :data:`IN_PROCESS`)."""
    workers = options.workers or (usable_cores() if len(subs) > IN_PROCESS else 1)
    if workers <= 1:
        return _find(subs, options, store, _Here(), workers, stream)
    import concurrent.futures as cf  # only for a pool: they are a fiftieth of a small class's time
    import multiprocessing

    context = multiprocessing.get_context("fork")  # what is compared is here already: nothing to import
    _warm(options)
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        return _find(subs, options, store, pool, workers, stream)


def usable_cores() -> int:
    """The cores this process may run on (as ``grader.batch.local.usable_cores`` says; that module
    is not imported here: it brings the kernels' machinery, a third of this command's start-up)."""
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity on this system
        return os.cpu_count() or 1


def _warm(options: SimilarityOptions) -> None:
    """Read, once in this process, what every worker would read for itself (each notebook's
    released cells and code, their pieces, the reference's code): the workers are forked from
    it and find it read."""
    for notebook in NOTEBOOKS:
        released_cells(notebook)
        reference_code(notebook)
        boilerplate_hashes(boilerplate(notebook), options.k, max_line_chars=options.max_line_chars,
                           max_code_chars=options.max_code_chars)


def code_keys(subs: list[submissions.Submission], options: SimilarityOptions) -> dict[tuple[str, str], str]:
    """``{(student, file): key}``: what a submission's own code depends on (its bytes, read through
    the grader's one door, ``submissions.content_hash``; the released notebooks; how a document
    is read), under which the gradebook keeps it."""
    released = digest("\0".join((NOTEBOOKS_DIR / f"{nb}.ipynb").read_text(encoding="utf-8") for nb in NOTEBOOKS))
    basis = f"{READING};{options.key};{released}"
    return {(s.student, s.path.name): digest(f"{basis}\0{s.student}\0{s.path.name}\0{submissions.content_hash(s.path)}")
            for s in subs}


def _find(subs, options: SimilarityOptions, store: SimilarityStore, pool, workers: int, stream) -> Findings:
    keys = code_keys(subs, options)
    kept = store.codes(set(keys.values()))
    codes, left = [], []
    todo = []
    for sub in subs:
        found = kept.get(keys[(sub.student, sub.path.name)])
        if found is None:
            todo.append(sub)
        else:
            codes.append(StudentCode(Owner(clean(sub.student), clean(sub.path.name)), found["notebook"],
                                     found["functions"], found["whole"], found["left_out"]))
    chunks = [todo[k::4 * workers] for k in range(4 * workers)]
    for c, n in pool.map(read_code, chunks, [options] * len(chunks)):
        codes += c
        left += n
    fresh = {(c.owner.name, c.owner.file): c for c in codes}
    store.set_codes({keys[(s.student, s.path.name)]: {"notebook": c.notebook, "functions": c.functions, "whole": c.whole,
                                                      "left_out": c.left_out}
                     for s in todo if (c := fresh.get((clean(s.student), clean(s.path.name)))) is not None})
    order = {(s.student, s.path.name): k for k, s in enumerate(subs)}
    codes.sort(key=lambda c: order.get((c.owner.name, c.owner.file), 0))
    left.sort(key=lambda n: order.get((n.student, n.file), 0))
    texts: dict[str, str] = {}
    owners: dict[tuple[str, str], dict[str, list[Owner]]] = defaultdict(lambda: defaultdict(list))
    jobs: list[GroupJob] = []
    bases: dict[str, str] = {}
    for notebook in NOTEBOOKS:
        mine = [c for c in codes if c.notebook == notebook]
        if not mine:
            continue
        ref = kept_reference(notebook, store.kept, store.keep)  # a rerun reads no file of the reference
        released = boilerplate(notebook)
        bases[notebook] = digest(f"{options.key};{READING}\0{released}")
        groups = [(WHOLE, {c.owner: c.whole for c in mine}, ref.whole)]
        groups += [(t, {c.owner: c.functions[t] for c in mine if t in c.functions},
                    ref.functions[t]) for t in NOTEBOOKS[notebook]]
        for function, student_docs, reference_docs in groups:
            students: dict[str, str] = {}
            for owner, text in student_docs.items():
                if text.strip():
                    doc = digest(text)
                    students[doc] = texts[doc] = text
                    owners[(notebook, function)][doc].append(owner)
            if not students:
                continue
            references: dict[str, str] = {}
            for owner, text in reference_docs.items():
                doc = digest(text)
                references[doc] = texts[doc] = text
                owners[(notebook, function)][doc].append(owner)
            weights = {d: sum(not o.is_reference for o in owners[(notebook, function)][d]) for d in students}
            jobs.append(GroupJob(notebook, function, students, references, released, options.k, options.threshold,
                                 options.min_chars, max_line_chars=options.max_line_chars,
                                 max_code_chars=options.max_code_chars, weights=weights,
                                 common_share=options.common_share, common_min=options.common_min))
    # A small class compared here keeps every document as read (Findings.kept: the page reads none
    # again, and locates only the pairs it shows); a large one would keep too much memory.
    keep = isinstance(pool, _Here) and len(subs) <= IN_PROCESS
    documents = {}
    located: dict[tuple[str, str], dict] = {}
    for k, j in enumerate(jobs):
        documents[(j.notebook, j.function)] = digest(
            f"{options.common_share};{options.common_min}\0" + ";".join(f"{d}*{w}" for d, w in sorted(j.weights.items()))
            + "\0" + ";".join(sorted(j.references)))
        kept = store.group(bases[j.notebook], j.function)
        same = kept is not None and kept[0] == documents[(j.notebook, j.function)]
        common, expected = (kept[1], None) if same else (None, kept[1] if kept is not None else None)
        basis = group_basis(bases[j.notebook], j.function, common if same else expected)
        sizes, pairs = store.known(basis, {*j.students, *j.references})
        located[(j.notebook, j.function)] = store.matches(basis, {*j.students, *j.references}) if same else {}
        jobs[k] = replace(j, common=common, expected=expected, sizes=sizes, known=pairs,
                          locate=0 if keep else options.shown,  # kept: the page locates what it shows
                          located=frozenset(located[(j.notebook, j.function)]))
    kept: dict = {}
    reader = Reader(_parts(codes, {j.notebook for j in jobs}), max_line_chars=options.max_line_chars,
                    max_code_chars=options.max_code_chars) if keep else None
    results = run(jobs, pool, stream, kept if keep else None, reader)
    for (notebook, function), r in results.items():
        basis = group_basis(bases[notebook], function, r.common)
        store.store(basis, r.sizes, r.new)
        store.store_matches(basis, r.ranges)
        store.set_group(bases[notebook], function, documents[(notebook, function)], r.common)
        r.ranges = {**located[(notebook, function)], **r.ranges}
    computed = sum(r.computed for r in results.values())
    found = Findings(options, codes, left, results, texts, {k: dict(v) for k, v in owners.items()}, computed,
                     sum(j.count for j in jobs) - computed)
    found.bases = {key: group_basis(bases[key[0]], key[1], r.common) for key, r in results.items()}
    found.kept = kept
    return found


def group_basis(notebook_basis: str, function: str, common) -> str:
    """What a group's figures depend on: its notebook's basis, and the pieces left out of its
    documents for being most of the class's (:func:`~grader.similarity.compare.common_pieces`)."""
    import hashlib

    import numpy as np

    pieces = np.asarray(common if common is not None else [], dtype="<i8").tobytes()
    return digest(f"{notebook_basis};{function};{hashlib.sha256(pieces).hexdigest()}")


def _parts(codes: list[StudentCode], notebooks: set[str]) -> dict[str, tuple[str, int]]:
    """``{a function's code: (its notebook's code, where it starts there)}`` for the students'
    functions and the reference's (:class:`~grader.similarity.compare.Reader`)."""
    parts: dict[str, tuple[str, int]] = {}

    def add(part: str, whole: str) -> None:
        if part.strip() and part not in parts and (at := part_at(whole, part)) is not None:
            parts[part] = (whole, at)

    for c in codes:
        for text in c.functions.values():
            add(text, c.whole)
    for notebook in sorted(notebooks):
        ref = reference_code(notebook)
        for docs in ref.functions.values():
            for owner, text in docs.items():
                if owner in ref.whole:
                    add(text, ref.whole[owner])
    return parts


def run(jobs: list[GroupJob], pool, stream=None, kept: dict | None = None,
        reader: Reader | None = None) -> dict[tuple[str, str], GroupResult]:
    """Each job's result, computed in ``pool`` (a process pool, or :class:`_Here`), the longest
    first; ``kept``: where :func:`compare_group` keeps the documents it reads, ``reader``: what
    reads them (both in this process)."""
    jobs = sorted(jobs, key=lambda j: -(j.count - len(j.known)))
    results = {}
    with _bar(sum(j.count for j in jobs), stream) as bar:
        if isinstance(pool, _Here):
            for job in jobs:
                results[(job.notebook, job.function)] = compare_group(job, kept, reader)
                bar.update(job.count)
            return results
        import concurrent.futures as cf

        futures = {pool.submit(compare_group, job, kept): job for job in jobs}
        for future in cf.as_completed(futures):
            job = futures[future]
            results[(job.notebook, job.function)] = future.result()
            bar.update(job.count)
    return results


class _Here:
    """What stands for a pool of workers when there is one: each call run at once, in this
    process (``map`` as ``concurrent.futures.Executor.map`` does, its results in order)."""

    def __enter__(self) -> "_Here":
        return self

    def __exit__(self, *exc) -> None:
        return None

    def map(self, fn, *iterables):
        return map(fn, *iterables)


def _bar(total: int, stream):
    """A progress bar on ``stream`` when it is a terminal (into a log, a bar is only noise), else
    one that shows nothing; tqdm is imported only for a terminal. The bar has no monitor thread:
    the workers are forked, and a thread in the parent at a fork is one more thing to go wrong."""
    isatty = getattr(stream, "isatty", None)
    if stream is None or not callable(isatty) or not isatty():
        return _NoBar()
    from tqdm import tqdm

    class Bar(tqdm):
        monitor_interval = 0

    return Bar(total=total, file=stream, unit="pair", unit_scale=True, mininterval=0.5,
               bar_format="[{bar:24}] {n_fmt}/{total_fmt} pairs compared · ETA {remaining}")


class _NoBar:
    """A progress bar that shows nothing."""

    def __enter__(self) -> "_NoBar":
        return self

    def __exit__(self, *exc) -> None:
        return None

    def update(self, n: int = 1) -> None:
        return None
