"""The similarity figures in the gradebook: a rerun on unchanged code reuses them.

Tables in the grader's SQLite gradebook (``OUT/gradebook.sqlite`` unless told otherwise), beside
the grades:

* ``similarity_bases``: what a figure depends on besides the two documents (the comparison's
  settings and the released code taken out), numbered;
* ``similarity_documents``: each document's digest and how many characters it has to compare;
* ``similarity_pairs``: the overlap of every pair of documents compared, both shares packed in
  one integer (4 decimal places each), so a document changed or added is compared again and
  every other pair is read back, without fingerprinting anything;
* ``similarity_latest``: what the last run found, in short, for the class report's section.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from grader.similarity.compare import Overlap

SCHEMA = """
CREATE TABLE IF NOT EXISTS similarity_bases (
    id    INTEGER PRIMARY KEY,
    basis TEXT NOT NULL UNIQUE
);
CREATE TABLE IF NOT EXISTS similarity_documents (
    basis INTEGER NOT NULL,
    doc   BLOB NOT NULL,
    size  INTEGER NOT NULL,
    PRIMARY KEY (basis, doc)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_pairs (
    basis  INTEGER NOT NULL,
    a      BLOB NOT NULL,
    b      BLOB NOT NULL,
    shares INTEGER NOT NULL,
    PRIMARY KEY (basis, a, b)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_latest (
    id      INTEGER PRIMARY KEY CHECK (id = 1),
    summary TEXT NOT NULL,
    made_at REAL NOT NULL
);
"""
_SCALE = 10_000  # 4 decimal places
_BASE = 100_000  # above the largest share, 1.0 * _SCALE


def pack(o: Overlap) -> int:
    """Both shares of an overlap in one integer (they have 4 decimal places).

    Examples
    --------
    >>> o = Overlap(0.125, 1.0)
    >>> pack(o), unpack(pack(o)) == o
    (125010000, True)
    """
    return round(o.a_in_b * _SCALE) * _BASE + round(o.b_in_a * _SCALE)


def unpack(shares: int) -> Overlap:
    a, b = divmod(shares, _BASE)
    return Overlap(a / _SCALE, b / _SCALE)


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

    def _basis(self, basis: str) -> int:
        self.db.execute("INSERT OR IGNORE INTO similarity_bases (basis) VALUES (?)", (basis,))
        return self.db.execute("SELECT id FROM similarity_bases WHERE basis = ?", (basis,)).fetchone()[0]

    def known(self, basis: str, docs: set[str]) -> tuple[dict[str, int], dict[tuple[str, str], Overlap]]:
        """The stored sizes of ``docs`` and overlaps of pairs of them, under ``basis``."""
        b = self._basis(basis)
        wanted = {bytes.fromhex(d): d for d in docs}
        sizes = {wanted[doc]: size for doc, size in
                 self.db.execute("SELECT doc, size FROM similarity_documents WHERE basis = ?", (b,)) if doc in wanted}
        pairs = {}
        for a, c, shares in self.db.execute("SELECT a, b, shares FROM similarity_pairs WHERE basis = ?", (b,)):
            if a in wanted and c in wanted:
                pairs[(wanted[a], wanted[c])] = unpack(shares)
        return sizes, pairs

    def store(self, basis: str, sizes: dict[str, int], overlaps: list[tuple[str, str, Overlap]]) -> None:
        """Keep ``sizes`` and ``overlaps`` (``(a, b, overlap)``, ``a < b``), in one transaction."""
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            b = self._basis(basis)
            self.db.executemany("INSERT OR REPLACE INTO similarity_documents VALUES (?, ?, ?)",
                                [(b, bytes.fromhex(d), s) for d, s in sizes.items()])
            self.db.executemany("INSERT OR REPLACE INTO similarity_pairs VALUES (?, ?, ?, ?)",
                                [(b, bytes.fromhex(x), bytes.fromhex(y), pack(o)) for x, y, o in overlaps])

    def set_latest(self, summary: dict) -> None:
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO similarity_latest VALUES (1, ?, ?)",
                            (json.dumps(summary, allow_nan=False), time.time()))

    def latest(self) -> dict | None:
        """What the last run found (:meth:`set_latest`), or ``None`` before any."""
        row = self.db.execute("SELECT summary FROM similarity_latest WHERE id = 1").fetchone()
        return json.loads(row[0]) if row else None
