"""The similarity figures in the gradebook: a rerun on unchanged code reuses them.

Two tables in the grader's SQLite gradebook (``OUT/gradebook.sqlite`` unless told otherwise),
beside the grades:

* ``similarity_pairs``: the overlap of every pair of documents that have anything in common,
  keyed by what the figure depends on (the comparison's settings and the released code taken
  out) and by the two documents' digests, so a document changed or added is compared again
  and every other pair is read back;
* ``similarity_latest``: what the last run found, in short, for the class report's section.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from grader.similarity.compare import Overlap

SCHEMA = """
CREATE TABLE IF NOT EXISTS similarity_pairs (
    basis  TEXT NOT NULL,
    a      TEXT NOT NULL,
    b      TEXT NOT NULL,
    a_in_b REAL NOT NULL,
    b_in_a REAL NOT NULL,
    PRIMARY KEY (basis, a, b)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_latest (
    id      INTEGER PRIMARY KEY CHECK (id = 1),
    summary TEXT NOT NULL,
    made_at REAL NOT NULL
);
"""


class SimilarityStore:
    """The similarity tables of the gradebook at ``path`` (created when missing)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.db = sqlite3.connect(str(self.path), timeout=60, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.executescript(SCHEMA)

    def close(self) -> None:
        self.db.close()

    def known(self, basis: str, docs: set[str]) -> dict[tuple[str, str], Overlap]:
        """Every stored pair of ``basis`` between two of ``docs``."""
        found = {}
        for a, b, a_in_b, b_in_a in self.db.execute(
                "SELECT a, b, a_in_b, b_in_a FROM similarity_pairs WHERE basis = ?", (basis,)):
            if a in docs and b in docs:
                found[(a, b)] = Overlap(a_in_b, b_in_a)
        return found

    def store(self, basis: str, overlaps: dict[tuple[str, str], Overlap]) -> None:
        """Keep ``overlaps`` (``a < b``), in one transaction."""
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.executemany("INSERT OR REPLACE INTO similarity_pairs VALUES (?, ?, ?, ?, ?)",
                                [(basis, a, b, o.a_in_b, o.b_in_a) for (a, b), o in overlaps.items()])

    def set_latest(self, summary: dict) -> None:
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO similarity_latest VALUES (1, ?, ?)",
                            (json.dumps(summary, allow_nan=False), time.time()))

    def latest(self) -> dict | None:
        """What the last run found (:func:`set_latest`), or ``None`` before any."""
        try:
            row = self.db.execute("SELECT summary FROM similarity_latest WHERE id = 1").fetchone()
        except sqlite3.DatabaseError:
            return None
        return json.loads(row[0]) if row else None
