"""Where results go: a JSON file per submission, the SQLite gradebook, and ``grades.csv``.

Every write is atomic (a temporary file renamed into place, a SQLite transaction), so a grader
killed at any moment leaves either the old state or the new one, never half of either.
"""

from __future__ import annotations

import csv
import json
import sqlite3
import time
from collections.abc import Iterable
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.outputs.atomic import write_atomic  # noqa: F401 - where the results' writers import it from
from grader.outputs.numbers import score_csv as _fmt
from grader.results import SubmissionResult
from grader.submissions import SetAside
from grader.untrusted import csv_cell

SCHEMA = """
CREATE TABLE IF NOT EXISTS results (
    student        TEXT NOT NULL,
    notebook       TEXT NOT NULL,
    content_hash   TEXT NOT NULL,
    grader_version TEXT NOT NULL,
    seed           TEXT NOT NULL,
    result         TEXT NOT NULL,
    graded_at      REAL NOT NULL,
    PRIMARY KEY (student, notebook, content_hash, grader_version, seed)
);
CREATE TABLE IF NOT EXISTS latest (
    student  TEXT NOT NULL,
    notebook TEXT NOT NULL,
    content_hash TEXT NOT NULL,
    grader_version TEXT NOT NULL,
    seed TEXT NOT NULL,
    PRIMARY KEY (student, notebook)
);
CREATE TABLE IF NOT EXISTS students (
    student TEXT PRIMARY KEY,
    seen_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS set_aside (
    student  TEXT NOT NULL,
    path     TEXT NOT NULL,
    folder   TEXT NOT NULL,
    notebook TEXT NOT NULL,
    why      TEXT NOT NULL,
    instead  TEXT,
    PRIMARY KEY (student, path)
);
CREATE TABLE IF NOT EXISTS settings (
    name  TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
"""


def result_path(out: Path, result: SubmissionResult) -> Path:
    return Path(out) / result.student / f"{result.notebook}.json"


def write_result(out: Path, result: SubmissionResult) -> Path:
    """``OUT/<student>/<notebook>.json``: the result's JSON (``SubmissionResult.to_json``)."""
    path = result_path(out, result)
    write_atomic(path, json.dumps(result.to_json(), indent=2, sort_keys=False, allow_nan=False) + "\n")
    return path


class SecretMismatch(Exception):
    """The gradebook's results were drawn with another instructor secret than the one given."""


class Gradebook:
    """Every result, keyed by student, notebook, content hash, grader version and seed label.

    ``latest`` points, for each student and notebook, at the result of the file graded last
    (reused or graded again: either way it is what that student's file now earns); a grader
    failure is kept there too, so no output shows an earlier file's grade in its place, but it is
    never reused. ``students`` holds every student a batch has seen, with or without a notebook.
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.db = sqlite3.connect(str(self.path), timeout=60, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        self.db.executescript(SCHEMA)
        columns = {row[1] for row in self.db.execute("PRAGMA table_info(results)")}
        if "infrastructure" not in columns:  # a gradebook from before grader failures were kept
            self.db.execute("ALTER TABLE results ADD COLUMN infrastructure INTEGER NOT NULL DEFAULT 0")

    def close(self) -> None:
        self.db.close()

    def lookup(self, student: str, notebook: str, content_hash: str, version: str, seed: str) -> SubmissionResult | None:
        row = self.db.execute(
            "SELECT result FROM results WHERE student=? AND notebook=? AND content_hash=? AND grader_version=? AND seed=? "
            "AND infrastructure=0",
            (student, notebook, content_hash, version, seed),
        ).fetchone()
        return SubmissionResult.from_json(json.loads(row[0])) if row else None

    def store(self, result: SubmissionResult, content_hash: str) -> None:
        """Keep ``result`` as the latest of its student and notebook (a grader failure too, which
        ``lookup`` never returns, so the next run grades that file again)."""
        key = (result.student, result.notebook, content_hash, result.grader_version, result.seed or "")
        text = json.dumps(result.to_json(), allow_nan=False)
        failed = int(bool(result.infrastructure))
        with self.db:  # one transaction: both rows or neither
            self.db.execute("BEGIN IMMEDIATE")
            verb = "IGNORE" if failed else "REPLACE"  # a failure never over a result of the same file that was graded
            self.db.execute(f"INSERT OR {verb} INTO results VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                            (*key, text, time.time(), failed))
            self.db.execute("INSERT OR REPLACE INTO latest VALUES (?, ?, ?, ?, ?)", key)

    def reuse(self, result: SubmissionResult, content_hash: str) -> None:
        """Make the stored ``result`` (from ``lookup``) the latest again: the file it is the
        result of is the one handed in now, whatever was graded in between."""
        key = (result.student, result.notebook, content_hash, result.grader_version, result.seed or "")
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO latest VALUES (?, ?, ?, ?, ?)", key)

    def latest(self) -> list[SubmissionResult]:
        """The latest result of every student and notebook, grader failures included
        (``infrastructure`` set), sorted by student and notebook."""
        rows = self.db.execute(
            "SELECT r.result, r.infrastructure FROM latest l "
            "JOIN results r USING (student, notebook, content_hash, grader_version, seed) "
            "ORDER BY l.student, l.notebook"
        ).fetchall()
        return [_with_failure(SubmissionResult.from_json(json.loads(text)), failed) for text, failed in rows]

    def note_students(self, students: list[str]) -> None:
        """Remember every student a batch saw, those with nothing to grade too."""
        now = time.time()
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.executemany("INSERT OR REPLACE INTO students VALUES (?, ?)", [(s, now) for s in set(students)])

    def students(self) -> list[str]:
        """Every student seen by a batch or holding a result, sorted."""
        rows = self.db.execute("SELECT student FROM students UNION SELECT student FROM latest").fetchall()
        return sorted(r[0] for r in rows)

    def keep_set_aside(self, looked_in: set[Path], notes: list[SetAside]) -> None:
        """The files graded nowhere, as a batch that looked in the folders ``looked_in`` found
        them: what was set aside in those folders before is replaced, elsewhere kept (an nbgrader
        batch of one assignment does not look in another's folder)."""
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.executemany("DELETE FROM set_aside WHERE folder=?", [(str(f),) for f in looked_in])
            self.db.executemany("INSERT OR REPLACE INTO set_aside VALUES (?, ?, ?, ?, ?, ?)", [
                (x.student, str(x.path), str(x.path.parent), x.notebook, x.why,
                 None if x.instead is None else str(x.instead)) for x in notes])

    def set_aside(self, student: str) -> list[SetAside]:
        """The files of ``student``'s graded nowhere, by path."""
        rows = self.db.execute("SELECT path, notebook, why, instead FROM set_aside WHERE student=? ORDER BY path",
                               (student,)).fetchall()
        return [SetAside(student, Path(path), notebook, why, None if instead is None else Path(instead))
                for path, notebook, why, instead in rows]

    def hold_secret(self, fingerprint: str, *, matches_results, new_secret: bool = False) -> None:
        """Refuse a secret other than the one these results were drawn with.

        ``fingerprint`` names the secret without revealing it (``seeds.fingerprint``). A
        gradebook that holds results keeps the fingerprint of their secret; another one raises
        ``SecretMismatch`` unless ``new_secret``. A gradebook from before fingerprints were kept
        is checked with ``matches_results(result) -> bool`` (its seed labels) on a result.
        """
        row = self.db.execute("SELECT value FROM settings WHERE name='secret'").fetchone()
        if row is None:
            sample = self.db.execute(
                "SELECT result FROM results WHERE seed != '' ORDER BY graded_at DESC LIMIT 1").fetchone()
            if sample is not None and not matches_results(SubmissionResult.from_json(json.loads(sample[0]))) \
                    and not new_secret:
                raise SecretMismatch("the results here were drawn with another instructor secret")
        elif row[0] != fingerprint and not new_secret:
            raise SecretMismatch(f"the results here were drawn with another instructor secret (fingerprint "
                                 f"{row[0]}, not {fingerprint})")
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO settings VALUES ('secret', ?)", (fingerprint,))


def _with_failure(result: SubmissionResult, failed: int) -> SubmissionResult:
    return result.with_(infrastructure=True) if failed and not result.infrastructure else result


def latest_results(results_dir: Path, gradebook: Path | None = None) -> list[SubmissionResult]:
    """The latest result of every student and notebook in ``results_dir``'s gradebook (or ``gradebook``).

    Raises
    ------
    FileNotFoundError
        When there is no gradebook (nothing was graded into ``results_dir``).
    """
    book_path = Path(gradebook or Path(results_dir) / "gradebook.sqlite")
    if not book_path.exists():
        raise FileNotFoundError(f"{book_path}: no gradebook here (grade first: jgrade grade ... --out {results_dir})")
    book = Gradebook(book_path)
    try:
        return book.latest()
    finally:
        book.close()


def write_grades_csv(out: Path, students: list[str], results: list[SubmissionResult], *,
                     assigned: Iterable[str] | None = None) -> Path:
    """A row per student (every student of the input, even one with nothing graded), a column per notebook.

    A cell is the score of the latest result; ``0`` for a file that could not be graded; empty
    where nothing was handed in or the grader failed on the file (no grade yet: the next run
    grades it again). ``total`` and ``max_total`` count the notebooks ``assigned`` (those an
    nbgrader course has released, say), every notebook of the course when it is ``None``; a
    notebook not handed in counts 0 of its points.
    """
    by = {(r.student, r.notebook): r for r in results}
    columns = list(EXERCISES)  # an unrecognised file has its result and feedback, not a column
    counted = set(columns if assigned is None else assigned) & set(columns)
    path = Path(out) / "grades.csv"
    lines = []
    header = ["student", *columns, "total", "max_total"]
    max_total = sum(e.max_score for name, e in EXERCISES.items() if name in counted)
    for student in sorted(set(students)):
        row = [csv_cell(student)]  # a folder's name is the student's: never a live formula
        total = 0.0
        for nb in columns:
            r = by.get((student, nb))
            if r is None or r.infrastructure:  # nothing handed in, or not graded yet: no grade to show
                row.append("")
            elif not r.graded:
                row.append("0")
            else:
                row.append(_fmt(r.score))
                total += r.score if nb in counted else 0.0
        row += [_fmt(total), _fmt(max_total)]
        lines.append(row)
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(lines)
    write_atomic(path, buf.getvalue())
    return path
