"""Fingerprints of code and their overlap: copydetect's winnowing, as MOSS does it.

What is compared is a document's code with everything that does not change it taken out, and
only what is left is measured. :func:`strip_ignored` takes out, in one pass over the text,
comments, blank lines, indentation, line continuations and the contents of every string
(docstrings and f-strings too), and makes each ``;`` a line break. :func:`normalise` reads what
is left with Pygments' Python lexer, as copydetect does, writing every name ``V`` (a function
being defined ``F``, a class ``O``; builtins keep theirs) and every string ``"S"``, without
layout; then a document is read up to its first ``max_code_chars`` characters of that code,
and a line with more than ``max_line_chars`` of it is left out (a data table pasted in: no one
writes one by hand). So nothing a copy is padded with that the comparison
ignores anyway (long comments, docstrings or names, blank lines, tabs, ``;``, line breaks)
can push its code out of what is compared; and no document costs more than one pass over its
text plus reading what the limits keep.

copydetect (``CodeFingerprint``, ``compare_files``) hashes every piece of ``k`` characters of the
normalised code. Two documents share the code their common pieces cover: renaming variables,
re-indenting or re-commenting a copy changes nothing, and reordering statements only loses the
pieces that straddle a moved boundary. The pieces of the released notebook's code (stubs,
docstrings, given helpers) are taken out of every document first, so code everyone was given
is never counted as shared.

Every piece is kept (window 1), so the figures do not depend on the hash values and are the
same in every process. One group (a notebook's documents, or one function's) is compared in one
process: :func:`compare_group` is what a worker runs.
"""

from __future__ import annotations

import io
import itertools
import logging
import re
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from copydetect import CodeFingerprint, compare_files
from pygments.lexers.python import PythonLexer
from pygments.token import Comment, Name, String, Text

from grader.options import SimilarityOptions

#: How a document is read (:func:`normalise`): the gradebook keeps figures under it, so figures
#: read another way are never reused.
READING = "ignored-out-then-limited-1"
_LINE = SimilarityOptions.max_line_chars
_CODE = SimilarityOptions.max_code_chars

# What strip_ignored takes out. Every match starts at one of the characters in the leading set,
# so that `re` skips from one to the next in C; the lookbehind then says which it was. A
# string's body never backtracks, and a string left open (only where the code does not parse)
# ends at its line's end, so no text costs more than one pass and an open quote cannot swallow
# the cells after it. A line break followed straight by code is left as it is.
_IGNORED = re.compile(r"""
    ['"\#\n\\;] (?:
        (?<=') (?P<single> ''(?:[^'\\]|\\[\s\S]|'(?!''))*+''' | ''[^\n]*+
                         | (?:[^'\\\n]|\\[\s\S])*+(?:'|(?=\n)|\Z) )
      | (?<=") (?P<double> \"\"(?:[^"\\]|\\[\s\S]|"(?!\"\"))*+\"\"\" | \"\"[^\n]*+
                         | (?:[^"\\\n]|\\[\s\S])*+(?:"|(?=\n)|\Z) )
      | (?<=\#) (?P<comment> [^\n]*+ )
      | (?<=\n) (?P<blank> (?=[^\S\n]|\#|\n) (?:[^\S\n]*+(?:\#[^\n]*+)?\n)*+ [^\S\n]*+ )
      | (?<=\\) (?P<continued> \n(?:[^\S\n]*+\\\n)*+ [^\S\n]*+ )
      | (?<=;) (?P<semicolon> [;\s]*+ ) )
""", re.VERBOSE)
#: What each is replaced by: a string by a short one, a continued line by the line it goes on.
_PUT = {"single": "'S'", "double": "'S'", "comment": "", "blank": "\n", "continued": " ", "semicolon": "\n"}


def _put(m: re.Match) -> str:
    return _PUT[m.lastgroup]


def strip_ignored(text: str) -> str:
    """``text`` without comments, blank lines, indentation, line continuations or the contents
    of strings (each literal becomes ``'S'``), and with ``;`` made a line break.

    Examples
    --------
    >>> print(strip_ignored("x = 'a; b'  # c\\n\\n\\n    y = 1; z = '''doc\\n'''\\n"))
    x = 'S'
    y = 1
    z = 'S'
    <BLANKLINE>
    """
    return _IGNORED.sub(_put, text)


@dataclass(frozen=True)
class Stripped:
    """A text as :func:`strip_ignored` leaves it, with where each piece of it was.

    ``text`` is made of pieces, each kept as it was or put in for something taken out: piece
    ``i`` starts at ``at[i]`` in ``text`` and stands for ``raw_start[i]:raw_end[i]`` of the
    original.
    """

    text: str
    at: np.ndarray
    raw_start: np.ndarray
    raw_end: np.ndarray
    kept: np.ndarray

    @classmethod
    def of(cls, text: str) -> "Stripped":
        """``strip_ignored(text)``, with where each piece was.

        Examples
        --------
        >>> s = Stripped.of("x = 'a; b'  # c\\ny = 1\\n")
        >>> s.text == strip_ignored("x = 'a; b'  # c\\ny = 1\\n"), s.original(4, 7)
        (True, (4, 10))
        """
        pieces: list[str] = []
        places: list[tuple[int, int, int, bool]] = []
        length = done = 0
        for m in _IGNORED.finditer(text):
            for put, start, end, kept in ((text[done:m.start()], done, m.start(), True),
                                          (_PUT[m.lastgroup], m.start(), m.end(), False)):
                if put:
                    pieces.append(put)
                    places.append((length, start, end, kept))
                    length += len(put)
            done = m.end()
        if done < len(text):
            pieces.append(text[done:])
            places.append((length, done, len(text), True))
        table = np.array(places, dtype=np.int64).reshape(-1, 4)
        return cls("".join(pieces), table[:, 0], table[:, 1], table[:, 2], table[:, 3].astype(bool))

    def original(self, start: int, end: int) -> tuple[int, int]:
        """Where ``text[start:end]`` (not empty) is in the original: a piece put in stands for all
        it replaced."""
        i, j = np.searchsorted(self.at, [start, end - 1], side="right") - 1
        first = self.raw_start[i] + (start - self.at[i] if self.kept[i] else 0)
        last = self.raw_start[j] + (end - self.at[j]) if self.kept[j] else self.raw_end[j]
        return int(first), int(last)

    def originals(self, starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`original` of many ranges at once."""
        i = np.searchsorted(self.at, starts, side="right") - 1
        j = np.searchsorted(self.at, ends - 1, side="right") - 1
        first = np.where(self.kept[i], self.raw_start[i] + (starts - self.at[i]), self.raw_start[i])
        last = np.where(self.kept[j], self.raw_start[j] + (ends - self.at[j]), self.raw_end[j])
        return first, last


_LEXER = PythonLexer()
#: Characters given to Pygments at a time (then on to the line's end), so that a line left out
#: is not read to its end.
_BLOCK = 1 << 16
#: Names no one chooses, kept as they are, as copydetect keeps them.
_FIXED = (Name.Builtin, Name.Exception, Name.Variable.Magic)
_KINDS: dict = {}


def _kind(ttype) -> str:
    """What a token becomes: ``""`` nothing (layout), ``"string"``, ``"text"`` its own text,
    ``"fixed"`` its own text unless it follows a dot, or the letters that stand for a name."""
    if ttype not in _KINDS:
        _KINDS[ttype] = ("" if ttype in Text or ttype in Comment else "string" if ttype in String
                         else "F" if ttype in Name.Function else "O" if ttype in Name.Class
                         else "@V" if ttype in Name.Decorator else "fixed" if any(ttype in f for f in _FIXED)
                         else "V" if ttype in Name else "text")
    return _KINDS[ttype]


def _tokens(source: str, skip: list[int]):
    """Pygments' tokens of ``source`` as ``(position, type, text)``, read a block of lines at a
    time (every line break of a stripped text ends a line of code); once ``skip`` holds a
    position, reading goes on from the line after it."""
    pos = 0
    while pos < len(source):
        stop = source.find("\n", min(pos + _BLOCK, len(source)))
        stop = len(source) if stop < 0 else stop + 1
        for i, ttype, value in _LEXER.get_tokens_unprocessed(source[pos:stop]):
            yield pos + i, ttype, value
            if skip:
                break
        if skip:
            after = source.find("\n", skip.pop())
            stop = len(source) if after < 0 else after + 1
        pos = stop


@dataclass
class Normalised:
    """A document as it is compared (:func:`normalise`).

    Attributes
    ----------
    code : str
        The normalised code: names ``V``, ``F``, ``O``, strings ``"S"``, no layout, the limits applied.
    long_lines : int
        Lines left out for having more than ``max_line_chars`` characters of code.
    cut : bool
        Whether code past the document's first ``max_code_chars`` characters of it was left out.
    stripped : Stripped or None
        What Pygments read, and where each piece of it was (``where=True`` only).
    text : str
        The document's own text (``where=True`` only).
    """

    code: str
    long_lines: int = 0
    cut: bool = False
    stripped: Stripped | None = None
    text: str = ""
    _at: list | np.ndarray = field(default_factory=list, repr=False)  # where each token's code starts in `code`
    _spans: list | np.ndarray = field(default_factory=list, repr=False)  # that token, in `stripped`

    def original(self, start: int, end: int) -> tuple[int, int]:
        """Where ``code[start:end]`` (not empty) is in the document's own text (``where=True``)."""
        i, j = np.searchsorted(self._at, [start, end - 1], side="right") - 1
        return self.stripped.original(int(self._spans[i][0]), int(self._spans[j][1]))

    def tokens(self, start: int, end: int) -> list[tuple[int, int]]:
        """Where the tokens of ``code[start:end]`` (not empty) are in the document's own text,
        those with nothing but whitespace between them taken together: a comment between two is
        not part of what they stand for (``where=True``).

        Examples
        --------
        >>> doc = normalise("x = 1  # one\\ny = 2\\n", where=True)
        >>> doc.code, [doc.text[a:b] for a, b in doc.tokens(0, len(doc.code))]
        ('V=1V=2', ['x = 1', 'y = 2'])
        """
        i, j = np.searchsorted(self._at, [start, end - 1], side="right") - 1
        found: list[tuple[int, int]] = []
        spans = self._spans[i:j + 1]
        firsts, lasts = self.stripped.originals(spans[:, 0], spans[:, 1])
        for a, b in zip(firsts.tolist(), lasts.tolist()):
            if found and not self.text[found[-1][1]:a].strip():
                found[-1] = (found[-1][0], b)
            else:
                found.append((a, b))
        return found


def normalise(text: str, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE,
              where: bool = False) -> Normalised:
    """``text`` as it is compared: what :func:`strip_ignored` leaves, read with Pygments, names
    and strings replaced, then the limits applied to that; ``where``: keep where each piece was.

    A document is read up to its first ``max_code_chars`` characters of code, and a line of it
    (of the stripped text: a line continued with a backslash is one, and a statement after a
    ``;`` one of its own) with more than ``max_line_chars`` is left out, read no further than that.

    Examples
    --------
    >>> normalise("def f(x):  # twice\\n    '''Doc.'''\\n    return 2 * len(x); y = x\\n").code
    'defF(V):"S"return2*len(V)V=V'
    >>> n = normalise("x = 1\\ny = [" + "1, " * 600 + "]  # data\\nz = 2\\n", max_line_chars=1000)
    >>> n.code, n.long_lines
    ('V=1V=2', 1)
    """
    stripped = Stripped.of(text) if where else None
    source = stripped.text if where else strip_ignored(text)
    doc = Normalised("", stripped=stripped, text=text if where else "")
    parts: list[str] = []
    kept = left = 0  # characters of code read: kept, and left out in long lines
    line: list[tuple[str, int, int]] = []  # the current line's tokens: (code, start, end)
    width = 0  # the current line's characters of code
    skip: list[int] = []
    rest = len(source)  # where reading stopped
    after_dot = False  # whether the last token read was a dot

    def end_line() -> None:
        nonlocal kept, left, width
        if width > max_line_chars:
            doc.long_lines += 1
            left += width
        else:
            for code, start, end in line:
                parts.append(code)
                if where:
                    doc._at.append(kept)
                    doc._spans.append((start, end))
                kept += len(code)
        line.clear()
        width = 0

    for i, ttype, value in _tokens(source, skip):
        kind = _kind(ttype)
        if not kind:
            if "\n" in value:
                end_line()
                if kept + left >= max_code_chars:
                    rest = i + len(value)
                    break
            continue
        if kind == "string" and line and line[-1][0] == '"S"' and line[-1][2] == i:
            line[-1] = ('"S"', line[-1][1], i + len(value))  # the same literal, read on
            continue
        if kind == "fixed":  # np.abs is an attribute, however far the dot is: Pygments sees only np.abs
            kind = "V" if after_dot else "text"
        after_dot = value == "." and kind == "text"
        code = '"S"' if kind == "string" else value if kind == "text" else kind
        line.append((code, i, i + len(value)))
        width += len(code)
        if width > max_line_chars:
            end_line()  # left out: the rest of it is not read
            skip.append(i)
            if kept + left >= max_code_chars:
                rest = len(source) if source.find("\n", i) < 0 else source.find("\n", i)
                break
    else:
        end_line()
    code = "".join(parts)
    doc.code = code[:max_code_chars]
    if where:
        doc._at, doc._spans = np.array(doc._at, dtype=np.int64), np.array(doc._spans, dtype=np.int64).reshape(-1, 2)
    doc.cut = len(code) > max_code_chars or bool(source[rest:].strip())
    return doc


def _winnowed(code: str, k: int, boilerplate: np.ndarray | None) -> CodeFingerprint:
    """copydetect's fingerprint of normalised ``code`` (it is not read again)."""
    with _quiet():
        return CodeFingerprint("code.py", k, 1, boilerplate=boilerplate, filter=False, fp=io.StringIO(code))


def fingerprint(text: str, k: int, boilerplate: np.ndarray | None = None, *, max_line_chars: int = _LINE,
                max_code_chars: int = _CODE) -> CodeFingerprint:
    """The fingerprint of ``text`` as :func:`normalise` reads it, without the pieces in ``boilerplate``.

    Examples
    --------
    >>> a = fingerprint("def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n", k=10)
    >>> b = fingerprint("def g(y):\\n    # the same, renamed\\n    return np.cross(y, [0, 0, 1]) * 2.0 + y[0]\\n", k=10)
    >>> overlap(a, b)
    Overlap(a_in_b=1.0, b_in_a=1.0)
    """
    return _winnowed(normalise(text, max_line_chars=max_line_chars, max_code_chars=max_code_chars).code, k,
                     boilerplate)


@lru_cache(maxsize=16)
def boilerplate_hashes(text: str, k: int, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE) -> np.ndarray:
    """The pieces of ``text`` (the released code), to take out of every document (each
    notebook's once in a process: its groups share them; the array is not to be changed)."""
    if not text.strip():
        return np.array([])
    fp = fingerprint(text, k, max_line_chars=max_line_chars, max_code_chars=max_code_chars)
    return np.unique(np.fromiter(fp.hashes, dtype=np.int64))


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
    where ``compare_files`` loops over the shared pieces in Python. ``coverage`` is how many
    characters its pieces cover (copydetect's ``token_coverage``), and stays right once
    :meth:`without` has taken pieces out."""

    __slots__ = ("fp", "unique", "hashes", "positions", "coverage", "k")

    def __init__(self, fp: CodeFingerprint):
        self.fp = fp
        self.k = fp.k
        self.unique = np.array(sorted(fp.hashes), dtype=np.int64)
        pairs = sorted((int(h), int(p)) for h, ps in fp.hash_idx.items() for p in ps)
        self.hashes = np.array([h for h, _ in pairs], dtype=np.int64)
        self.positions = np.array([p for _, p in pairs], dtype=np.int64)
        self.coverage = int(fp.token_coverage) if fp.filtered_code else 0

    def without(self, common: np.ndarray) -> "Print":
        """This fingerprint with the pieces whose hash is in ``common`` (sorted) taken out."""
        if common.size == 0 or self.unique.size == 0:
            return self
        out = object.__new__(Print)
        out.fp, out.k = self.fp, self.k
        out.unique = self.unique[~_member(self.unique, common)]
        keep = ~_member(self.hashes, common)
        out.hashes, out.positions = self.hashes[keep], self.positions[keep]
        out.coverage = _covered(out.positions, self.k)
        return out


def _member(values: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """Which of ``values`` are in ``sorted_set``."""
    if sorted_set.size == 0:
        return np.zeros(values.shape, dtype=bool)
    at = np.minimum(np.searchsorted(sorted_set, values), sorted_set.size - 1)
    return sorted_set[at] == values


def _covered(positions: np.ndarray, k: int) -> int:
    """How many characters the pieces of ``k`` characters starting at ``positions`` cover."""
    if positions.size == 0:
        return 0
    ps = np.unique(positions)
    return int(np.minimum(np.diff(ps), k).sum()) + k


def common_pieces(prints: dict[str, "Print"], weights: dict[str, int], share: float, least: int) -> np.ndarray:
    """The hashes (sorted) found in more than ``share`` of the students and in at least ``least``
    of them: ``prints`` their documents', ``weights`` how many students handed each in.

    Examples
    --------
    >>> docs = {d: Print(fingerprint(f"def f(x):\\n    return np.linalg.norm(x) + {d}\\n", k=10)) for d in "123456"}
    >>> shared = common_pieces(docs, dict.fromkeys(docs, 1), 0.3, 5)
    >>> shared.size > 0, docs["1"].without(shared).coverage < docs["1"].coverage
    (True, True)
    """
    students = sum(weights.get(d, 1) for d in prints)
    if not prints or students < least:
        return np.array([], dtype=np.int64)
    hashes = np.concatenate([p.unique for p in prints.values()])
    if hashes.size == 0:
        return np.array([], dtype=np.int64)
    counts = np.repeat([weights.get(d, 1) for d in prints], [p.unique.size for p in prints.values()])
    values, where = np.unique(hashes, return_inverse=True)
    held = np.bincount(where, weights=counts)
    return values[(held > share * students) & (held >= least)]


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
    k = a.k

    def share(x: Print) -> float:
        if not x.coverage:
            return 0.0
        at = np.minimum(np.searchsorted(shared, x.hashes), shared.size - 1)
        ps = np.sort(x.positions[shared[at] == x.hashes])
        covered = int(np.minimum(np.diff(ps), k).sum()) + k
        return round(min(float(covered / x.coverage), 1.0), 4)

    return Overlap(share(a), share(b))


def matches(a: CodeFingerprint, b: CodeFingerprint, a_doc: Normalised, b_doc: Normalised
            ) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Where the shared code is, in each document's own text: ``(start, end)`` character ranges
    (``a_doc`` and ``b_doc``: the documents normalised with ``where=True``)."""
    _, _, (slices_a, slices_b) = compare_files(a, b)
    return _ranges(slices_a, a_doc), _ranges(slices_b, b_doc)


def _ranges(slices, doc: Normalised) -> list[tuple[int, int]]:
    slices = np.asarray(slices)
    if slices.ndim != 2 or slices.shape[1] == 0:
        return []
    return [span for s, e in zip(slices[0], slices[1]) if e > s for span in doc.tokens(int(s), int(e))]


@dataclass(frozen=True)
class GroupJob:
    """One group to compare: a notebook's documents, or one function's.

    ``students`` and ``references`` map a document's id to its text; every pair of two student
    documents and every (student, reference) pair is compared, except those in ``known``
    (``{(a, b): Overlap}`` with ``a < b``, from the gradebook, as ``sizes`` holds the documents'
    sizes). Pairs at or above ``threshold`` whose documents both have ``min_chars`` are listed.
    A document is fingerprinted only when something about it is not known, read with the
    limits ``max_line_chars`` and ``max_code_chars`` (:func:`normalise`).

    The pieces held by more than ``common_share`` of the students (``weights``: how many handed
    each document in) and by ``common_min`` of them are left out (:func:`common_pieces`).
    ``common`` is that set when it is known (the gradebook has it for these very documents);
    otherwise every student document is fingerprinted to find it, and ``known`` (figures under
    ``expected``, the set the gradebook had for this group) is used only if it comes out the same.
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
    max_line_chars: int = _LINE
    max_code_chars: int = _CODE
    weights: dict[str, int] = field(default_factory=dict)
    common_share: float = 1.0
    common_min: int = 1
    common: np.ndarray | None = None
    expected: np.ndarray | None = None
    locate: int = 0
    located: frozenset = frozenset()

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
    common: np.ndarray = field(default_factory=lambda: np.array([], dtype=np.int64))
    ranges: dict[tuple[str, str], tuple[list, list]] = field(default_factory=dict)
    located_late: set[tuple[str, str]] = field(default_factory=set)  # located for the page, not by the comparison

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
    limits = {"max_line_chars": job.max_line_chars, "max_code_chars": job.max_code_chars}
    bp = None
    fps: dict[str, Print] = {}
    read: dict[str, Normalised] = {}
    common = job.common
    known = job.known

    def fp(doc: str) -> Print:
        """The document's fingerprint, made once: read with where each piece was, so that the
        code it shares is located from this very fingerprint (:func:`locate`)."""
        nonlocal bp
        if doc not in fps:
            if bp is None:
                bp = boilerplate_hashes(job.boilerplate, job.k, **limits)
            read[doc] = normalise(texts[doc], where=True, **limits)
            fps[doc] = Print(_winnowed(read[doc].code, job.k, bp))
            if common is not None and common.size:
                fps[doc] = fps[doc].without(common)
        return fps[doc]

    if common is None:
        if job.common_share >= 1.0:
            common = np.array([], dtype=np.int64)
        else:
            whole = {doc: fp(doc) for doc in job.students}
            common = common_pieces(whole, job.weights, job.common_share, job.common_min)
            for doc in whole:
                fps[doc] = fps[doc].without(common)
        expected = job.expected if job.expected is not None else np.array([], dtype=np.int64)
        if not np.array_equal(common, expected):
            known = {}
    sizes = {doc: job.sizes[doc] if doc in job.sizes and known else fp(doc).coverage for doc in texts}
    overlaps: dict[tuple[str, str], Overlap] = {}
    new = []
    for a, b in job.pairs():
        found = known.get((a, b))
        if found is None:
            found = fast_overlap(fp(a), fp(b))
            new.append((a, b, found))
        if found.a_in_b or found.b_in_a:
            overlaps[(a, b)] = found
    listed = {(a, b) for (a, b), o in overlaps.items()
              if o.score >= job.threshold and min(sizes[a], sizes[b]) >= job.min_chars}
    listed |= {(doc, doc) for doc in job.students if sizes[doc] >= job.min_chars}  # handed in alike by two
    ranges = {}
    if job.locate:
        score = {ab: 1.0 if ab[0] == ab[1] else overlaps[ab].score for ab in listed}
        first = sorted(listed, key=lambda ab: (-score[ab], ab))
        cut = min(job.locate, len(first))
        while cut < min(len(first), 2 * job.locate) and score[first[cut]] == score[first[cut - 1]]:
            cut += 1  # the page orders ties its own way: the pairs tied with the last are located too
        for a, b in first[:cut]:
            if (a, b) not in job.located:
                pa, pb = fp(a), fp(b)
                ranges[(a, b)] = locate(pa, pb, read[a], read[b])
    return GroupResult(job.notebook, job.function, sizes, overlaps, new, listed, common, ranges)


def locate(a: Print, b: Print, a_doc: Normalised, b_doc: Normalised) -> tuple[list, list]:
    """Where the code two fingerprints share is, in each document's own text: ``(start, end)``
    character ranges (``a_doc``, ``b_doc``: the documents as read for ``a`` and ``b``, with
    ``where=True``), from the pieces left once the released and the common code are taken out.

    Examples
    --------
    >>> x, y = (normalise(t, where=True) for t in ("a = np.cross(w, [0, 0, 1]) * 2.0 + w[0]\\nb = 1\\n",
    ...                                              "z = 7\\nc = np.cross(v, [0, 0, 1]) * 2.0 + v[0]\\n"))
    >>> ra, rb = locate(Print(_winnowed(x.code, 10, None)), Print(_winnowed(y.code, 10, None)), x, y)
    >>> x.text[slice(*ra[0])], y.text[slice(*rb[0])]
    ('a = np.cross(w, [0, 0, 1]) * 2.0 + w[0]', 'c = np.cross(v, [0, 0, 1]) * 2.0 + v[0]')
    """
    shared = np.intersect1d(a.unique, b.unique, assume_unique=True)

    def spans(x: Print, doc: Normalised) -> list[tuple[int, int]]:
        if shared.size == 0 or x.positions.size == 0:
            return []
        ps = np.unique(x.positions[_member(x.hashes, shared)])
        if ps.size == 0:
            return []
        breaks = np.flatnonzero(np.diff(ps) > x.k)
        starts = np.concatenate([ps[:1], ps[breaks + 1]])
        ends = np.concatenate([ps[breaks], ps[-1:]]) + x.k
        return [span for s, e in zip(starts.tolist(), ends.tolist()) for span in doc.tokens(s, min(e, len(doc.code)))]

    return spans(a, a_doc), spans(b, b_doc)


class Locator:
    """Where two documents of a group match, for the pairs the page shows side by side: each
    document read once, in this process, against the released code of its notebook, with the
    limits ``max_line_chars`` and ``max_code_chars``."""

    def __init__(self, k: int, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE):
        self.k = k
        self.limits = {"max_line_chars": max_line_chars, "max_code_chars": max_code_chars}
        self._boilerplate: dict[str, np.ndarray] = {}
        self._docs: dict[tuple[str, str], tuple[CodeFingerprint, Normalised]] = {}

    def matches(self, released: str, a: tuple[str, str], b: tuple[str, str], common: np.ndarray | None = None):
        """``(ranges in a, ranges in b)`` for the documents ``a`` and ``b`` (``(id, text)`` each),
        the pieces in ``common`` (the group's: :func:`common_pieces`) left out as the released code is."""
        extra = b"" if common is None or not common.size else common.tobytes()
        key = (released, extra)
        if released not in self._boilerplate:
            self._boilerplate[released] = boilerplate_hashes(released, self.k, **self.limits)
        if key not in self._boilerplate:
            self._boilerplate[key] = np.union1d(self._boilerplate[released], common)
        bp = self._boilerplate[key]
        found = []
        for doc, text in (a, b):
            if (key, doc) not in self._docs:
                normal = normalise(text, where=True, **self.limits)
                self._docs[(key, doc)] = (_winnowed(normal.code, self.k, bp), normal)
            found.append(self._docs[(key, doc)])
        (fa, na), (fb, nb) = found
        return matches(fa, fb, na, nb)


class _quiet:
    """copydetect logs a warning for an empty document; here an empty one just has nothing."""

    def __enter__(self):
        self.level = logging.root.manager.disable
        logging.disable(logging.WARNING)

    def __exit__(self, *exc):
        logging.disable(self.level)
