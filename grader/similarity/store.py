"""The similarity figures in the gradebook: a rerun on unchanged code reuses them.

Tables in the grader's SQLite gradebook (``OUT/gradebook.sqlite`` unless told otherwise), beside
the grades:

* ``similarity_bases``: what a figure depends on besides the two documents (the comparison's
  settings and the released code taken out), numbered;
* ``similarity_documents``: each document's digest and how many characters it has to compare;
* ``similarity_pairs``: the overlap of every pair of documents compared, both shares packed in
  one integer (4 decimal places each), so a document changed or added is compared again and
  every other pair is read back, without fingerprinting anything;
* ``similarity_groups``: per group (a notebook's whole code, or one function) the documents it
  was last compared with and the pieces most of the class shares, left out of every document
  (:func:`~grader.similarity.compare.common_pieces`): a rerun on the same documents knows them
  without fingerprinting anything;
* ``similarity_matches``: where two documents' shared code is, for the pairs the page shows side
  by side, so that a rerun reads them back instead of fingerprinting those documents again;
* ``similarity_codes``: each submission's own code as it was read (by the hash of the file's bytes,
  the released notebooks' and how a document is read), so that a rerun on unchanged files
  parses no notebook again;
* ``similarity_kept``: what is worked out from the course's own files alone (the reference's
  documents: :func:`~grader.similarity.reference.kept_reference`), by a digest of what it is
  worked out from, with a digest of the text kept, so that a text cut short is not read;
* ``similarity_latest``: what the last run found, in short, for the class report's section.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from pathlib import Path

import numpy as np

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
CREATE TABLE IF NOT EXISTS similarity_groups (
    basis    INTEGER NOT NULL,
    function TEXT NOT NULL,
    docs     TEXT NOT NULL,
    common   BLOB NOT NULL,
    PRIMARY KEY (basis, function)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_matches (
    basis  INTEGER NOT NULL,
    a      BLOB NOT NULL,
    b      BLOB NOT NULL,
    ranges TEXT NOT NULL,
    PRIMARY KEY (basis, a, b)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_codes (
    key  TEXT PRIMARY KEY,
    code TEXT NOT NULL
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS similarity_kept (
    key   TEXT PRIMARY KEY,
    text  TEXT NOT NULL,
    check_digest TEXT NOT NULL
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
        # WAL with NORMAL syncs at checkpoints, not at every commit (a run commits some hundred
        # times): the gradebook stays whole if the machine stops, and loses at most the last
        # figures, which a rerun computes again.
        self.db.execute("PRAGMA synchronous=NORMAL")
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
            blob = {d: bytes.fromhex(d) for d in {*(x for x, _, _ in overlaps), *(y for _, y, _ in overlaps)}}
            self.db.executemany("INSERT OR REPLACE INTO similarity_pairs VALUES (?, ?, ?, ?)",
                                [(b, blob[x], blob[y], round(o.a_in_b * _SCALE) * _BASE + round(o.b_in_a * _SCALE))
                                 for x, y, o in overlaps])  # pack(o), written out

    def matches(self, basis: str, docs: set[str]) -> dict[tuple[str, str], tuple[list, list]]:
        """Where the pairs of ``docs`` kept under ``basis`` match (:meth:`store_matches`)."""
        b = self._basis(basis)
        wanted = {bytes.fromhex(d): d for d in docs}
        found = {}
        for a, c, ranges in self.db.execute("SELECT a, b, ranges FROM similarity_matches WHERE basis = ?", (b,)):
            if a in wanted and c in wanted:
                ra, rb = json.loads(ranges)
                found[(wanted[a], wanted[c])] = ([tuple(r) for r in ra], [tuple(r) for r in rb])
        return found

    def store_matches(self, basis: str, ranges: dict[tuple[str, str], tuple[list, list]]) -> None:
        """Keep where each pair ``(a, b)`` of ``ranges`` matches: ``(ranges in a, ranges in b)``."""
        if not ranges:
            return
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            b = self._basis(basis)
            self.db.executemany("INSERT OR REPLACE INTO similarity_matches VALUES (?, ?, ?, ?)",
                                [(b, bytes.fromhex(x), bytes.fromhex(y), json.dumps([list(map(list, ra)), list(map(list, rb))]))
                                 for (x, y), (ra, rb) in ranges.items()])

    def codes(self, keys: set[str]) -> dict[str, dict]:
        """The codes kept under ``keys`` (:meth:`set_codes`): ``{key: {"notebook", "functions",
        "whole", "left_out"}}``."""
        found = {}
        for key, code in self.db.execute("SELECT key, code FROM similarity_codes"):
            if key in keys:
                found[key] = json.loads(code)
        return found

    def set_codes(self, codes: dict[str, dict]) -> None:
        if not codes:
            return
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.executemany("INSERT OR REPLACE INTO similarity_codes VALUES (?, ?)",
                                [(k, json.dumps(c)) for k, c in codes.items()])

    def group(self, basis: str, function: str) -> tuple[str, np.ndarray] | None:
        """``(docs, common)`` kept for a group under ``basis`` (:meth:`set_group`), or ``None``."""
        row = self.db.execute("SELECT docs, common FROM similarity_groups WHERE basis = ? AND function = ?",
                              (self._basis(basis), function)).fetchone()
        return (row[0], np.frombuffer(row[1], dtype="<i8").astype(np.int64)) if row else None

    def set_group(self, basis: str, function: str, docs: str, common: np.ndarray) -> None:
        """Keep the digest of a group's documents and the pieces left out of them."""
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO similarity_groups VALUES (?, ?, ?, ?)",
                            (self._basis(basis), function, docs, np.asarray(common, dtype="<i8").tobytes()))

    def kept(self, key: str) -> str | None:
        """The text kept under ``key`` (:meth:`keep`), or ``None``: none is, it is not whole (its
        digest is not the one kept with it), or the table is not as this module makes it."""
        try:
            row = self.db.execute("SELECT text, check_digest FROM similarity_kept WHERE key = ?", (key,)).fetchone()
        except sqlite3.Error:
            return None
        if row is None or not isinstance(row[0], str) or not isinstance(row[1], str):
            return None
        text, check = row
        return text if hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest() == check else None

    def keep(self, key: str, text: str) -> None:
        """Keep ``text`` under ``key``, in place of anything kept there (a store that cannot take
        it keeps nothing: what is kept is only ever saved work)."""
        try:
            with self.db:
                self.db.execute("BEGIN IMMEDIATE")
                self.db.execute("INSERT OR REPLACE INTO similarity_kept (key, text, check_digest) VALUES (?, ?, ?)",
                                (key, text, hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()))
        except sqlite3.Error:
            pass

    def set_latest(self, summary: dict) -> None:
        with self.db:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.execute("INSERT OR REPLACE INTO similarity_latest VALUES (1, ?, ?)",
                            (json.dumps(summary, allow_nan=False), time.time()))

    def latest(self) -> dict | None:
        """What the last run found (:meth:`set_latest`), or ``None`` before any."""
        row = self.db.execute("SELECT summary FROM similarity_latest WHERE id = 1").fetchone()
        return json.loads(row[0]) if row else None
