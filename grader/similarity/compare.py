"""Fingerprints of code and their overlap: copydetect's winnowing, as MOSS does it.

copydetect (``CodeFingerprint``, ``compare_files``) tokenises Python with Pygments and replaces
every name by ``V`` or ``F`` and every string by ``S``, drops comments and layout, and hashes
every piece of ``k`` characters of what is left. Two documents share the code their common
pieces cover: renaming variables, re-indenting or re-commenting a copy changes nothing, and
reordering statements only loses the pieces that straddle a moved boundary. The pieces of the
released notebook's code (stubs, docstrings, given helpers) are taken out of every document
first, so code everyone was given is never counted as shared.

Every piece is kept (window 1), so the figures do not depend on the hash values and are the
same in every process. One group (a notebook's documents, or one function's) is compared in one
process: :func:`compare_group` is what a worker runs.
"""

from __future__ import annotations

import io
import itertools
import logging
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from copydetect import CodeFingerprint, compare_files

#: The language every document is read as.
LANGUAGE = "python"


def fingerprint(text: str, k: int, boilerplate: np.ndarray | None = None) -> CodeFingerprint:
    """The fingerprint of ``text``, without the pieces in ``boilerplate``.

    Examples
    --------
    >>> a = fingerprint("def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n", k=10)
    >>> b = fingerprint("def g(y):\\n    # the same, renamed\\n    return np.cross(y, [0, 0, 1]) * 2.0 + y[0]\\n", k=10)
    >>> overlap(a, b)
    Overlap(a_in_b=1.0, b_in_a=1.0)
    """
    with _quiet():
        return CodeFingerprint("code.py", k, 1, boilerplate=boilerplate, fp=io.StringIO(text), language=LANGUAGE)


def boilerplate_hashes(text: str, k: int) -> np.ndarray:
    """The pieces of ``text`` (the released code), to take out of every document."""
    return np.unique(np.fromiter(fingerprint(text, k).hashes, dtype=np.int64)) if text.strip() else np.array([])


def size(fp: CodeFingerprint) -> int:
    """How many characters of the document are left to compare (covered by a piece that is not
    boilerplate)."""
    return int(fp.token_coverage)


@dataclass(frozen=True, slots=True)
class Overlap:
    """How much two documents share: ``a_in_b`` is the share of a's code also found in b."""

    a_in_b: float
    b_in_a: float

    @property
    def score(self) -> float:
        """The larger share: a short answer copied whole into a longer one scores 1."""
        return max(self.a_in_b, self.b_in_a)

    def swapped(self) -> "Overlap":
        return Overlap(self.b_in_a, self.a_in_b)


def overlap(a: CodeFingerprint, b: CodeFingerprint) -> Overlap:
    """The overlap of two fingerprints (copydetect's ``compare_files``), rounded to 4 places."""
    _, (a_in_b, b_in_a), _ = compare_files(a, b)
    return Overlap(round(min(float(a_in_b), 1.0), 4), round(min(float(b_in_a), 1.0), 4))


class Print:
    """A document's fingerprint as copydetect makes it, its pieces also kept as arrays sorted by
    hash, so that :func:`fast_overlap` finds what two documents share with a few array operations
    where ``compare_files`` loops over the shared pieces in Python."""

    __slots__ = ("fp", "unique", "hashes", "positions")

    def __init__(self, fp: CodeFingerprint):
        self.fp = fp
        self.unique = np.array(sorted(fp.hashes), dtype=np.int64)
        pairs = sorted((int(h), int(p)) for h, ps in fp.hash_idx.items() for p in ps)
        self.hashes = np.array([h for h, _ in pairs], dtype=np.int64)
        self.positions = np.array([p for _, p in pairs], dtype=np.int64)


def fast_overlap(a: Print, b: Print) -> Overlap:
    """:func:`overlap`, the same figures to the last digit, faster.

    copydetect's share of a's code found in b is the length of the union of the pieces of a
    (``k`` characters from each position) whose hash b also has, over a's ``token_coverage``;
    here that union is measured on the sorted positions: each adds ``k``, or its gap to the next
    when that is shorter. ``tests/similarity`` compares the two on the sample answers.

    Examples
    --------
    >>> a = fingerprint("def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n", k=10)
    >>> b = fingerprint("def g(y):\\n    z = y[1]\\n    return np.cross(y, [0, 0, 1]) * 2.0 + z\\n", k=10)
    >>> fast_overlap(Print(a), Print(b)) == overlap(a, b)
    True
    """
    shared = np.intersect1d(a.unique, b.unique, assume_unique=True)
    if shared.size == 0:
        return Overlap(0.0, 0.0)
    k = a.fp.k

    def share(x: Print) -> float:
        if not x.fp.filtered_code:
            return 0.0
        at = np.minimum(np.searchsorted(shared, x.hashes), shared.size - 1)
        ps = np.sort(x.positions[shared[at] == x.hashes])
        covered = int(np.minimum(np.diff(ps), k).sum()) + k
        return round(min(float(covered / x.fp.token_coverage), 1.0), 4)

    return Overlap(share(a), share(b))


def matches(a: CodeFingerprint, b: CodeFingerprint) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Where the shared code is, in each document's own text: ``(start, end)`` character ranges."""
    _, _, (slices_a, slices_b) = compare_files(a, b)
    return _ranges(slices_a), _ranges(slices_b)


def _ranges(slices) -> list[tuple[int, int]]:
    slices = np.asarray(slices)
    if slices.ndim != 2 or slices.shape[1] == 0:
        return []
    return [(int(s), int(e)) for s, e in zip(slices[0], slices[1])]


@dataclass(frozen=True)
class GroupJob:
    """One group to compare: a notebook's documents, or one function's.

    ``students`` and ``references`` map a document's id to its text; every pair of two student
    documents and every (student, reference) pair is compared, except those in ``known``
    (``{(a, b): Overlap}`` with ``a < b``, from the gradebook, as ``sizes`` holds the documents'
    sizes). Pairs at or above ``threshold`` whose documents both have ``min_chars`` are listed.
    A document is fingerprinted only when something about it is not known.
    """

    notebook: str
    function: str
    students: dict[str, str]
    references: dict[str, str]
    boilerplate: str
    k: int
    threshold: float
    min_chars: int
    known: dict[tuple[str, str], Overlap] = field(default_factory=dict)
    sizes: dict[str, int] = field(default_factory=dict)

    def pairs(self) -> list[tuple[str, str]]:
        """Every pair to compare, ``a < b`` (a document handed in by two students is one document)."""
        students = sorted(self.students)
        return [*itertools.combinations(students, 2),
                *((s, r) if s < r else (r, s) for s in students for r in sorted(self.references) if r != s)]

    @cached_property
    def count(self) -> int:
        return len(self.pairs())


@dataclass
class GroupResult:
    """What :func:`compare_group` found.

    Attributes
    ----------
    sizes : dict
        ``{document id: characters compared}``.
    overlaps : dict
        ``{(a, b): Overlap}`` for every pair with anything in common (``a < b``).
    new : list
        ``(a, b, Overlap)`` for every pair compared in this run, nothing in common included (the
        others came from ``known``).
    listed : set
        The pairs to list (``threshold`` and ``min_chars`` met), ``(d, d)`` for a document that
        may have been handed in by two students alike; :class:`Locator` finds where they match.
    """

    notebook: str
    function: str
    sizes: dict[str, int]
    overlaps: dict[tuple[str, str], Overlap]
    new: list[tuple[str, str, Overlap]]
    listed: set[tuple[str, str]]

    @property
    def computed(self) -> int:
        return len(self.new)


def compare_group(job: GroupJob) -> GroupResult:
    r"""Compare every pair of ``job``'s documents that ``job.known`` does not already hold.

    Examples
    --------
    >>> job = GroupJob("01_rigid_motion", "skew", {"a": "def skew(w):\n    x, y, z = w\n    return [[0, -z, y], [z, 0, -x], [-y, x, 0]]\n",
    ...                "b": "def skew(v):\n    p, q, r = v\n    return [[0, -r, q], [r, 0, -p], [-q, p, 0]]\n"},
    ...                {}, boilerplate="def skew(w):\n    raise NotImplementedError\n", k=15, threshold=0.5, min_chars=10)
    >>> result = compare_group(job)
    >>> result.overlaps[("a", "b")], result.computed, ("a", "b") in result.listed
    (Overlap(a_in_b=1.0, b_in_a=1.0), 1, True)
    """
    texts = {**job.students, **job.references}
    bp = None
    fps: dict[str, Print] = {}

    def fp(doc: str) -> Print:
        nonlocal bp
        if doc not in fps:
            if bp is None:
                bp = boilerplate_hashes(job.boilerplate, job.k)
            fps[doc] = Print(fingerprint(texts[doc], job.k, bp))
        return fps[doc]

    sizes = {doc: job.sizes[doc] if doc in job.sizes else size(fp(doc).fp) for doc in texts}
    overlaps: dict[tuple[str, str], Overlap] = {}
    new = []
    for a, b in job.pairs():
        found = job.known.get((a, b))
        if found is None:
            found = fast_overlap(fp(a), fp(b))
            new.append((a, b, found))
        if found.a_in_b or found.b_in_a:
            overlaps[(a, b)] = found
    listed = {(a, b) for (a, b), o in overlaps.items()
              if o.score >= job.threshold and min(sizes[a], sizes[b]) >= job.min_chars}
    listed |= {(doc, doc) for doc in job.students if sizes[doc] >= job.min_chars}  # handed in alike by two
    return GroupResult(job.notebook, job.function, sizes, overlaps, new, listed)
class Locator:
    """Where two documents of a group match, for the pairs the page shows side by side: each
    document fingerprinted once, in this process, against the released code of its notebook."""

    def __init__(self, k: int):
        self.k = k
        self._boilerplate: dict[str, np.ndarray] = {}
        self._fps: dict[tuple[str, str], CodeFingerprint] = {}

    def matches(self, released: str, a: tuple[str, str], b: tuple[str, str]):
        """``(ranges in a, ranges in b)`` for the documents ``a`` and ``b`` (``(id, text)`` each)."""
        if released not in self._boilerplate:
            self._boilerplate[released] = boilerplate_hashes(released, self.k)
        bp = self._boilerplate[released]
        fps = []
        for doc, text in (a, b):
            if (released, doc) not in self._fps:
                self._fps[(released, doc)] = fingerprint(text, self.k, bp)
            fps.append(self._fps[(released, doc)])
        return matches(*fps)


class _quiet:
    """copydetect logs a warning for an empty document; here an empty one just has nothing."""

    def __enter__(self):
        self.level = logging.root.manager.disable
        logging.disable(logging.WARNING)

    def __exit__(self, *exc):
        logging.disable(self.level)
