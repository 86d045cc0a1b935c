"""Fingerprints of code and their overlap: copydetect's winnowing, as MOSS does it.

What is compared is a document's code with everything that does not change it taken out, and
only what is left is measured. :func:`strip_ignored` takes out, in one pass over the text,
comments, blank lines, indentation, line continuations and the contents of every string
(docstrings and f-strings too), and makes each ``;`` a line break. :func:`normalise` reads what
is left as Pygments' Python lexer does (copydetect's reading, replayed in one pass of ``re`` by
:mod:`grader.similarity.tokens`), writing every name ``V`` (a function being defined ``F``, a
class ``O``; builtins keep theirs) and every string ``"S"``, without layout; then a document is
read up to its first ``max_code_chars`` characters of that code, and a line with more than
``max_line_chars`` of it is left out (a data table pasted in: no one writes one by hand). So
nothing a copy is padded with that the comparison ignores anyway (long comments, docstrings or
names, blank lines, tabs, ``;``, line breaks) can push its code out of what is compared; and no
document costs more than one pass over its text plus reading what the limits keep. A statement
that does nothing (``pass``, a constant stored in a name nothing reads: the padding of a
disguised copy) is left out of what is compared.

Every piece of ``k`` characters of the normalised code is hashed (:func:`piece_hashes`: the same
in every process, so that the gradebook can keep pieces by hash), and the figures are
copydetect's (``CodeFingerprint`` with a window of 1, ``compare_files``) to the last digit.
Two documents share the code their common pieces cover: renaming variables, re-indenting or
re-commenting a copy changes nothing, and reordering statements only loses the pieces that
straddle a moved boundary. The pieces of the released notebook's code (stubs, docstrings, given
helpers) are taken out of every document first, so code everyone was given is never counted as
shared.

One group (a notebook's documents, or one function's) is compared in one process:
:func:`compare_group` is what a worker runs.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from grader.options import SimilarityOptions
from grader.similarity.tokens import tokens as read_tokens

#: How a document is read (:func:`normalise`): the gradebook keeps figures under it, so figures
#: read another way are never reused.
READING = "ignored-out-then-limited-2"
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
_PUT_LENGTH = {group: len(put) for group, put in _PUT.items()}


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
        found = [(m.start(), m.end(), m.lastgroup) for m in _IGNORED.finditer(text)]
        puts = [_PUT[group] for _, _, group in found]
        matches = np.array([(start, end, len(put)) for (start, end, _), put in zip(found, puts)],
                           dtype=np.int64).reshape(-1, 3)
        # the text as strip_ignored leaves it: what is kept between the matches, and what stands for each
        between = [text[a:b] for a, b in zip([0, *(end for _, end, _ in found)],
                                             [*(start for start, _, _ in found), len(text)])]
        stripped = "".join(itertools.chain.from_iterable(zip(between, puts))) + between[-1]
        # the pieces in order: before each match what is kept of the text, then what stands for the
        # match; after the last, the rest of the text (each only when it is not empty)
        raw_start = np.empty(2 * len(matches) + 1, dtype=np.int64)
        raw_end = np.empty_like(raw_start)
        raw_start[0::2] = np.concatenate([[0], matches[:, 1]])
        raw_end[0::2] = np.concatenate([matches[:, 0], [len(text)]])
        raw_start[1::2], raw_end[1::2] = matches[:, 0], matches[:, 1]
        kept = np.zeros(raw_start.size, dtype=bool)
        kept[0::2] = True
        length = raw_end - raw_start
        length[1::2] = matches[:, 2]
        there = length > 0
        raw_start, raw_end, kept, length = raw_start[there], raw_end[there], kept[there], length[there]
        at = np.zeros(length.size, dtype=np.int64)
        np.cumsum(length[:-1], out=at[1:])
        return cls(stripped, at, raw_start, raw_end, kept)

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


#: Characters read at a time (then on to the line's end), so that a line left out is not read to
#: its end.
_BLOCK = 1 << 16


def _tokens(source: str, skip: list[int], fresh: list | None = None):
    """The tokens of ``source`` as ``(position, kind, text)`` (:func:`grader.similarity.tokens.tokens`),
    read a block of lines at a time (every line break of a stripped text ends a line of code);
    once ``skip`` holds a position, reading goes on from the line after it; ``fresh``: see
    :func:`~grader.similarity.tokens.tokens` (of a text of one block)."""
    pos = 0
    while pos < len(source):
        stop = source.find("\n", min(pos + _BLOCK, len(source)))
        stop = len(source) if stop < 0 else stop + 1
        for token in read_tokens(source, pos, stop, fresh, spaces=False):
            yield token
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
        What the tokeniser read, and where each piece of it was (``where=True`` only).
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
    _marks: np.ndarray | None = field(default=None, repr=False)  # see tokens()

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
        >>> doc = normalise("x = 1  # one\\ny = x\\n", where=True)
        >>> doc.code, [doc.text[a:b] for a, b in doc.tokens(0, len(doc.code))]
        ('V=1V=V', ['x = 1', 'y = x'])
        """
        return self.ranges(np.array([start]), np.array([end]))

    def ranges(self, starts: np.ndarray, ends: np.ndarray) -> list[tuple[int, int]]:
        """:meth:`tokens` of many ranges of the code at once (each not empty), in their order."""
        if starts.size == 0:
            return []
        i = np.searchsorted(self._at, starts, side="right") - 1
        j = np.searchsorted(self._at, ends - 1, side="right") - 1
        counts = j - i + 1
        first_of = np.concatenate([[0], np.cumsum(counts)[:-1]])  # where each range's tokens start
        which = np.arange(counts.sum()) - np.repeat(first_of - i, counts)  # every range's token indices
        spans = self._spans[which]
        firsts, lasts = self.stripped.originals(spans[:, 0], spans[:, 1])
        if self._marks is None:  # characters of the text that are not whitespace, up to each position
            chars = np.frombuffer(self.text.encode("utf-32-le", "surrogatepass"), dtype=np.uint32)
            self._marks = np.concatenate([[0], np.cumsum(~_is_whitespace(chars))])
        marks = self._marks
        # a token starts a range of its own unless only whitespace (or nothing) is between it and the last
        alone = np.ones(firsts.size, dtype=bool)
        alone[1:] = marks[firsts[1:]] - marks[np.minimum(lasts[:-1], firsts[1:])] > 0
        alone[first_of] = True
        heads = np.flatnonzero(alone)
        tails = np.concatenate([heads[1:] - 1, [firsts.size - 1]])
        return list(zip(firsts[heads].tolist(), lasts[tails].tolist()))


def normalise(text: str, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE,
              where: bool = False) -> Normalised:
    """``text`` as it is compared: what :func:`strip_ignored` leaves, read as Pygments reads it,
    names and strings replaced, then the limits applied to that, and the statements that do
    nothing left out; ``where``: keep where each piece was.

    A document is read up to its first ``max_code_chars`` characters of code, and a line of it
    (of the stripped text: a line continued with a backslash is one, and a statement after a
    ``;`` one of its own) with more than ``max_line_chars`` is left out, read no further than that.
    The limits count the statements that do nothing (:func:`_dead`), which are then left out.

    Examples
    --------
    >>> normalise("def f(x):  # twice\\n    '''Doc.'''\\n    return 2 * len(x); y = x\\n").code
    'defF(V):"S"return2*len(V)V=V'
    >>> n = normalise("x = 1\\ny = [" + "1, " * 600 + "]  # data\\nz = x\\n", max_line_chars=1000)
    >>> n.code, n.long_lines
    ('V=1V=V', 1)

    A statement that does nothing is not compared: ``pass``, and a constant stored in a name
    that nothing reads (a copy padded with them is its original):

    >>> normalise("def f(x):\\n    _k = 0\\n    y = 2 * x\\n    pass\\n    return y\\n").code
    'defF(V):V=2*VreturnV'
    """
    stripped = Stripped.of(text) if where else None
    source = stripped.text if where else strip_ignored(text)
    skip: list[int] = []
    return _read(text, stripped, source, _tokens(source, skip), skip, max_line_chars, max_code_chars, where)


def _read(text: str, stripped: "Stripped | None", source: str, tokens, skip: list[int], max_line_chars: int,
          max_code_chars: int, where: bool, reached: list | None = None, lines_read: list | None = None) -> Normalised:
    """:func:`normalise`'s reading of ``source`` (``text`` stripped), from its ``tokens`` (read
    by :func:`_tokens` with ``skip``); ``reached``, when given, is set to ``[characters of code
    read, whether reading stopped at a limit]``; ``lines_read``, when given, gets each line kept
    as :func:`_code` takes them, with where it starts in ``source`` and whether the reading
    was there as at a text's start (no bracket open, not after a dot)."""
    doc = Normalised("", stripped=stripped, text=text if where else "")
    lines: list[tuple[list, str | None, list]] = []  # each line kept: tokens, the name it may only store to, names
    kept = left = 0  # characters of code read: kept, and left out in long lines
    line: list[tuple[str, int, int]] = []  # the current line's tokens: (code, start, end)
    names: list[str] = []  # the current line's names, as written
    width = 0  # the current line's characters of code
    depth = 0  # brackets open
    starts_open = False  # whether the current line starts inside brackets
    rest = len(source)  # where reading stopped
    after_dot = False  # whether the last token read was a dot
    afresh = True  # whether the current line starts as a text does (no bracket open, not after a dot)
    stopped = False
    long_lines = 0
    brackets = _BRACKETS
    # Each line ends at a token with a line break, or when it is found too long (the rest of it is
    # not read); then, in both places, the same: a long line is counted, any other kept.
    for i, kind, value in tokens:
        if not kind:
            if "\n" not in value:
                continue
            if width > max_line_chars:
                long_lines += 1
                left += width
            elif line:
                dead = None if starts_open or depth else _dead(line, names)
                lines.append((line, dead, names))
                if lines_read is not None:
                    lines_read.append((line[0][1], afresh))
                kept += width
            line, names, width, starts_open, afresh = [], [], 0, depth > 0, not depth and not after_dot
            if kept + left >= max_code_chars:
                rest = i + len(value)
                stopped = True
                break
            continue
        if kind == "string" and line and line[-1][0] == '"S"' and line[-1][2] == i:
            line[-1] = ('"S"', line[-1][1], i + len(value))  # the same literal, read on
            continue
        if kind == "fixed":  # np.abs is an attribute, however far the dot is: Pygments sees only np.abs
            kind = "V" if after_dot else "text"
        if kind == "text":
            after_dot = value == "."
            code = value
            if value in brackets:
                depth = max(0, depth + brackets[value])
        else:
            after_dot = False
            if kind == "string":
                code = '"S"'
            else:
                code = kind
                if kind == "V":
                    names.append(value)
        line.append((code, i, i + len(value)))
        width += len(code)
        if width > max_line_chars:  # left out: the rest of it is not read
            long_lines += 1
            left += width
            line, names, width, starts_open, afresh = [], [], 0, depth > 0, not depth and not after_dot
            skip.append(i)
            if kept + left >= max_code_chars:
                rest = len(source) if source.find("\n", i) < 0 else source.find("\n", i)
                stopped = True
                break
    else:
        if width > max_line_chars:
            long_lines += 1
            left += width
        elif line:
            dead = None if starts_open or depth else _dead(line, names)
            lines.append((line, dead, names))
            if lines_read is not None:
                lines_read.append((line[0][1], afresh))
            kept += width
    doc.long_lines = long_lines
    doc.cut = _code(doc, lines, max_code_chars, where) > max_code_chars or bool(source[rest:].strip())
    if reached is not None:
        reached[:] = [kept + left, stopped]
    if lines_read is not None:
        lines_read[:] = [(start, fresh, kept_line) for (start, fresh), kept_line in zip(lines_read, lines)]
    return doc


def _code(doc: Normalised, lines: list, max_code_chars: int, where: bool, shift: int = 0) -> int:
    """Set ``doc``'s code (and, ``where``, where each token is, ``shift`` before where the
    ``lines`` say) from the ``lines`` read: ``(tokens, dead, names)`` each, a statement that does
    nothing (`pass`, or a constant stored in a name never read: ``dead``) left out; return how
    long the code is before ``max_code_chars`` cuts it."""
    used: set[str] = set()  # the names of the lines that are not dead
    for _, dead, names in lines:
        if dead is None:
            used.update(names)
    read = [token for tokens_, dead, _ in lines if dead is None or dead in used for token in tokens_]
    if read:
        parts, starts, ends = zip(*read)
    else:
        parts, starts, ends = (), (), ()
    code = "".join(parts)
    doc.code = code[:max_code_chars]
    if where:  # where each token's code starts in `code`, and where the token is in the stripped text
        at = np.zeros(len(parts), dtype=np.int64)
        if len(parts) > 1:
            np.cumsum(np.fromiter(map(len, parts[:-1]), dtype=np.int64, count=len(parts) - 1), out=at[1:])
        doc._at = at
        spans = np.column_stack([np.array(starts, dtype=np.int64), np.array(ends, dtype=np.int64)]).reshape(-1, 2)
        doc._spans = spans - shift if shift else spans
    return len(code)


#: The characters ``str.strip`` takes for whitespace (none is above U+3000).
_WHITESPACE = np.array([c for c in range(0x3001) if chr(c).isspace()], dtype=np.uint32)
_SPACE_TABLE = np.zeros(0x3001, dtype=bool)
_SPACE_TABLE[_WHITESPACE] = True


def _is_whitespace(chars: np.ndarray) -> np.ndarray:
    """Which of ``chars`` (code points) ``str.strip`` takes for whitespace: ``np.isin(chars,
    _WHITESPACE)``, by looking each up in a table."""
    low = chars <= 0x3000
    found = np.zeros(chars.shape, dtype=bool)
    found[low] = _SPACE_TABLE[chars[low]]
    return found
_BRACKETS = {"(": 1, "[": 1, "{": 1, ")": -1, "]": -1, "}": -1}
#: What a constant is, read as code: a number, a string, None, True, False, an empty list, tuple or dict.
_CONSTANT = re.compile(r'-?(?:\d[\w.]*|\.\d[\w]*)|"S"|None|True|False|\[\]|\(\)|\{\}')


def _dead(line: list[tuple[str, int, int]], names: list[str]) -> str | None:
    """Whether a whole statement (``line``'s tokens, not inside brackets) may do nothing: ``""``
    for ``pass``, the name for a constant stored in a name (``x = 0``: dead if nothing reads
    ``x``), else ``None``. A copy padded with statements that do nothing (a disguise) is
    compared without them, and so is any document."""
    codes = [c for c, _, _ in line]
    if codes == ["pass"]:
        return ""
    if len(codes) >= 3 and codes[0] == "V" and codes[1] == "=" and len(names) == 1 \
            and _CONSTANT.fullmatch("".join(codes[2:])):
        return names[0]
    return None


#: The base of the pieces' polynomial hash (odd, so that it is invertible modulo 2**64).
_BASE = np.uint64(0x9E3779B97F4A7C15)


def piece_hashes(code: str, k: int) -> np.ndarray:
    """A 64-bit hash of every piece of ``k`` characters of ``code``, the piece starting at each
    position: the same in every process (a gradebook keeps them), computed with a few array
    operations over the text.

    A piece's hash is the polynomial ``c[i] B^(k-1) + ... + c[i+k-1]`` modulo 2**64, finished
    with splitmix64's mix. It is worked out from prefix sums: with ``Q[m]`` the sum of
    ``c[t] B^-t`` for ``t < m`` (``B`` is odd, so it has an inverse modulo 2**64), the piece at
    ``i`` is ``B^(i+k-1) (Q[i+k] - Q[i])``: the same integers as adding up its ``k`` terms,
    since every operation is exact modulo 2**64 (numpy's unsigned integers wrap).

    Examples
    --------
    >>> h = piece_hashes("abcabc", 3)
    >>> len(h), bool(h[0] == h[3]), bool(h[0] == h[1])
    (4, True, False)
    """
    n = len(code) - k + 1
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    chars = np.frombuffer(code.encode("utf-32-le", "surrogatepass"), dtype=np.uint32).astype(np.uint64)
    m = chars.size
    inverse, power = _powers(m)
    q = np.zeros(m + 1, dtype=np.uint64)
    np.cumsum(chars * inverse[:m], out=q[1:])
    h = q[k:] - q[:n]
    h *= power[k - 1:k - 1 + n]
    return _mix(h)


def _mix(h: np.ndarray) -> np.ndarray:
    """splitmix64's finish of each of ``h`` (``uint64``, changed in place), a bijection: nearby
    pieces far apart; as ``int64``."""
    h ^= h >> np.uint64(30)
    h *= np.uint64(0xBF58476D1CE4E5B9)
    h ^= h >> np.uint64(27)
    h *= np.uint64(0x94D049BB133111EB)
    h ^= h >> np.uint64(31)
    return h.view(np.int64)


#: ``B^-1`` modulo 2**64 (``B * _INVERSE == 1`` modulo 2**64).
_INVERSE = np.uint64(pow(int(_BASE), -1, 1 << 64))
_POWERS: list = [np.ones(1, dtype=np.uint64), np.ones(1, dtype=np.uint64)]


def _powers(m: int) -> tuple[np.ndarray, np.ndarray]:
    """``(B^-t, B^t)`` for ``t`` in ``0 .. m - 1`` at least, modulo 2**64 (grown as needed, kept)."""
    inverse, power = _POWERS
    if inverse.size < m:
        size = max(m, 2 * inverse.size, 4096)
        inverse = np.cumprod(np.full(size, _INVERSE, dtype=np.uint64))
        inverse = np.concatenate([np.ones(1, dtype=np.uint64), inverse[:-1]])
        power = np.cumprod(np.full(size, _BASE, dtype=np.uint64))
        power = np.concatenate([np.ones(1, dtype=np.uint64), power[:-1]])
        _POWERS[:] = [inverse, power]
    return inverse, power


def _piece_hashes_by_terms(code: str, k: int) -> np.ndarray:
    """:func:`piece_hashes` as each piece's ``k`` terms added up (what the prefix sums are
    checked against)."""
    n = len(code) - k + 1
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    chars = np.frombuffer(code.encode("utf-32-le", "surrogatepass"), dtype=np.uint32).astype(np.uint64)
    h = np.zeros(n, dtype=np.uint64)
    for j in range(k):  # modulo 2**64: numpy's unsigned integers wrap
        h *= _BASE
        h += chars[j:j + n]
    return _mix(h)


def _pieces(code: str, k: int, boilerplate: np.ndarray | None) -> "Print":
    """The fingerprint of normalised ``code`` (it is not read again), as copydetect makes it with
    a window of 1: every piece, less those in ``boilerplate`` (sorted). As copydetect's, with
    boilerplate to take out only the last piece of a hash repeated in the document is kept
    (``np.intersect1d`` with ``assume_unique`` on its pieces, which repeat, takes the others for
    shared), so that the figures are copydetect's to the last digit."""
    hashes = piece_hashes(code, k)
    positions = np.argsort(hashes, kind="stable")  # by hash, then position: each position once
    hashes = hashes[positions]
    if boilerplate is not None and len(boilerplate):
        last = np.ones(hashes.size, dtype=bool)
        last[:-1] = hashes[1:] != hashes[:-1]
        last &= ~_member(hashes, np.asarray(boilerplate, dtype=np.int64))
        hashes, positions = hashes[last], positions[last]
    return Print.of_sorted(hashes, positions, k, bool(code))


def fingerprint(text: str, k: int, boilerplate: np.ndarray | None = None, *, max_line_chars: int = _LINE,
                max_code_chars: int = _CODE) -> "Print":
    """The fingerprint of ``text`` as :func:`normalise` reads it, without the pieces in ``boilerplate``.

    Examples
    --------
    >>> a = fingerprint("def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n", k=10)
    >>> b = fingerprint("def g(y):\\n    # the same, renamed\\n    return np.cross(y, [0, 0, 1]) * 2.0 + y[0]\\n", k=10)
    >>> fast_overlap(a, b)
    Overlap(a_in_b=1.0, b_in_a=1.0)
    """
    return _pieces(normalise(text, max_line_chars=max_line_chars, max_code_chars=max_code_chars).code, k,
                   boilerplate)


@lru_cache(maxsize=16)
def boilerplate_hashes(text: str, k: int, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE) -> np.ndarray:
    """The pieces of ``text`` (the released code), to take out of every document (each
    notebook's once in a process: its groups share them; the array is not to be changed)."""
    if not text.strip():
        return np.zeros(0, dtype=np.int64)
    code = normalise(text, max_line_chars=max_line_chars, max_code_chars=max_code_chars).code
    return _unique(piece_hashes(code, k))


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


class Print:
    """A document's fingerprint: its pieces' hashes (``unique``: each once, sorted), every piece
    as ``(hashes, positions)`` sorted by hash then position, and ``coverage``, how many
    characters its pieces cover (copydetect's ``token_coverage``), kept right once
    :meth:`without` has taken pieces out."""

    __slots__ = ("unique", "hashes", "positions", "coverage", "k")

    def __init__(self, hashes: np.ndarray, positions: np.ndarray, k: int, has_code: bool = True):
        self.k = k
        self.hashes, self.positions = hashes, positions
        self.unique = _unique(hashes)
        self.coverage = _covered(positions, k) if has_code else 0

    @classmethod
    def of_sorted(cls, hashes: np.ndarray, positions: np.ndarray, k: int, has_code: bool = True) -> "Print":
        """The same as ``Print(hashes, positions, k, has_code)`` for ``hashes`` sorted and
        ``positions`` each once (as :func:`_pieces` makes them), without sorting them again."""
        out = object.__new__(cls)
        out.k = k
        out.hashes, out.positions = hashes, positions
        first = np.ones(hashes.size, dtype=bool)
        first[1:] = hashes[1:] != hashes[:-1]
        out.unique = hashes[first]
        out.coverage = _covered(positions, k, distinct=True) if has_code else 0
        return out

    def without(self, common: np.ndarray) -> "Print":
        """This fingerprint with the pieces whose hash is in ``common`` (sorted) taken out."""
        if common.size == 0 or self.unique.size == 0:
            return self
        held = _member(self.unique, common)
        if not held.any():
            return self  # none of its pieces is in `common`: the same fingerprint
        out = object.__new__(Print)
        out.k = self.k
        out.unique = self.unique[~held]
        keep = ~_member(self.hashes, common)
        out.hashes, out.positions = self.hashes[keep], self.positions[keep]
        out.coverage = _covered(out.positions, self.k)
        return out


def _unique(values: np.ndarray) -> np.ndarray:
    """``np.unique(values)`` of a one-dimensional array of integers (sorted, each once), by
    sorting: ``np.unique`` itself looks up ``np.ma`` on its way, and importing that is more than
    a small class's worth of calls.

    Examples
    --------
    >>> _unique(np.array([3, 1, 3, 2], dtype=np.int64))
    array([1, 2, 3])
    """
    ordered = np.sort(values)
    if ordered.size < 2:
        return ordered
    first = np.empty(ordered.size, dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return ordered[first]


def _member(values: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """Which of ``values`` are in ``sorted_set``."""
    if sorted_set.size == 0:
        return np.zeros(values.shape, dtype=bool)
    at = np.minimum(np.searchsorted(sorted_set, values), sorted_set.size - 1)
    return sorted_set[at] == values


def _covered(positions: np.ndarray, k: int, distinct: bool = False) -> int:
    """How many characters the pieces of ``k`` characters starting at ``positions`` cover
    (``distinct``: no position is there twice, so sorting them is enough)."""
    if positions.size == 0:
        return 0
    ps = np.sort(positions) if distinct else _unique(positions)
    return int(np.minimum(np.diff(ps), k).sum()) + k


def common_pieces(prints: dict[str, "Print"], weights: dict[str, int], share: float, least: int) -> np.ndarray:
    """The hashes (sorted) found in more than ``share`` of the students and in at least ``least``
    of them: ``prints`` their documents', ``weights`` how many students handed each in.

    Examples
    --------
    >>> docs = {d: (fingerprint(f"def f(x):\\n    return np.linalg.norm(x) + {d}\\n", k=10)) for d in "123456"}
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
    """How much of each of two fingerprints' code the other has: copydetect's ``compare_files``
    figures to the last digit (rounded to 4 places), with a few array operations.

    copydetect's share of a's code found in b is the length of the union of the pieces of a
    (``k`` characters from each position) whose hash b also has, over a's ``token_coverage``;
    here that union is measured on the sorted positions: each adds ``k``, or its gap to the next
    when that is shorter. ``tests/similarity`` compares the two on the sample answers.

    Examples
    --------
    >>> a = fingerprint("def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n", k=10)
    >>> b = fingerprint("def g(y):\\n    z = y[1]\\n    return np.cross(y, [0, 0, 1]) * 2.0 + z\\n", k=10)
    >>> fast_overlap(a, b)
    Overlap(a_in_b=0.7027, b_in_a=0.65)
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


def all_overlaps(prints: dict[str, Print], pairs: list[tuple[str, str]]) -> dict[tuple[str, str], Overlap]:
    """:func:`fast_overlap` of each of ``pairs`` (of documents in ``prints``), the same figures,
    with a few array operations per document instead of per pair: for each document, each of its
    pieces is looked up once among every other document's (an index of the group's pieces), and
    the union of the pieces it shares with each is measured on the sorted positions, document by
    document, in one pass.

    Examples
    --------
    >>> texts = {"a": "def f(x):\\n    return np.cross(x, [0, 0, 1]) * 2.0 + x[0]\\n",
    ...          "b": "def g(y):\\n    z = y[1]\\n    return np.cross(y, [0, 0, 1]) * 2.0 + z\\n", "c": "q = 1\\n"}
    >>> docs = {d: fingerprint(t, k=10) for d, t in texts.items()}
    >>> found = all_overlaps(docs, [("a", "b"), ("a", "c")])
    >>> found[("a", "b")] == fast_overlap(docs["a"], docs["b"]), found[("a", "c")]
    (True, Overlap(a_in_b=0.0, b_in_a=0.0))
    """
    ids = sorted(prints)
    at = {d: i for i, d in enumerate(ids)}
    n = len(ids)
    k = next(iter(prints.values())).k if prints else 0
    index = np.concatenate([prints[d].unique for d in ids]) if ids else np.zeros(0, dtype=np.int64)
    owner = np.repeat(np.arange(n), [prints[d].unique.size for d in ids])
    order = np.argsort(index, kind="stable")
    index, owner = index[order], owner[order]
    wanted: dict[int, set[int]] = {}
    for a, b in pairs:
        wanted.setdefault(at[a], set()).add(at[b])
        wanted.setdefault(at[b], set()).add(at[a])
    covered = np.zeros(n * n, dtype=np.int64)  # covered[i * n + j]: characters of i's code found in j
    docs = [i for i in wanted if prints[ids[i]].coverage and prints[ids[i]].hashes.size]
    if docs:
        # each document's pieces in the order of their positions (each position is there once): the
        # entries of a pair of documents then come in that order, and sorting them by pair alone
        # (stably) leaves each pair's positions sorted, as sorting by pair and position would
        by_position = [np.argsort(prints[ids[i]].positions, kind="stable") for i in docs]
        hashes = np.concatenate([prints[ids[i]].hashes[o] for i, o in zip(docs, by_position)])
        positions = np.concatenate([prints[ids[i]].positions[o] for i, o in zip(docs, by_position)])
        sizes = np.array([prints[ids[i]].hashes.size for i in docs])
        lo = np.searchsorted(index, hashes, side="left")
        count = np.searchsorted(index, hashes, side="right") - lo
        # the documents a few at a time (each (piece, holder) is an entry; at most _ENTRIES at once)
        per_doc = np.add.reduceat(count, np.concatenate([[0], np.cumsum(sizes)[:-1]]))
        first = 0
        while first < len(docs):
            last = first + 1
            total = int(per_doc[first])
            while last < len(docs) and total + int(per_doc[last]) <= _ENTRIES:
                total += int(per_doc[last])
                last += 1
            a, b = int(sizes[:first].sum()), int(sizes[:last].sum())
            c = count[a:b]
            where = np.arange(total) - np.repeat(np.cumsum(c) - c - lo[a:b], c)  # each (piece, holder)
            doc_of = np.repeat(np.array(docs[first:last], dtype=np.int64) * n, sizes[first:last])
            pair = np.repeat(doc_of, c) + owner[where]
            pos = np.repeat(positions[a:b], c)
            # by pair alone, stably; as 16 bits (a radix sort) when every pair fits in them
            order = np.argsort(pair.astype(np.uint16) if n * n <= 1 << 16 else pair, kind="stable")
            pair, pos = pair[order], pos[order]
            same = pair[1:] == pair[:-1]
            gaps = np.where(same, np.minimum(np.diff(pos), k), 0)
            covered += np.bincount(pair[1:], weights=gaps, minlength=n * n).astype(np.int64)
            covered += k * (np.bincount(pair, minlength=n * n) > 0)
            first = last
    found = covered.reshape(n, n).tolist()  # Python's integers: the same quotients, read faster
    coverage = [prints[d].coverage for d in ids]

    def share(i: int, j: int) -> float:
        cov, c = coverage[i], found[i][j]
        return round(min(c / cov, 1.0), 4) if cov and c else 0.0

    return {(a, b): Overlap(share(at[a], at[b]), share(at[b], at[a])) for a, b in pairs}


#: The most (piece, document holding it) entries :func:`all_overlaps` works on at once.
_ENTRIES = 1 << 22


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


def compare_group(job: GroupJob, kept: dict | None = None, reader: "Reader | None" = None) -> GroupResult:
    r"""Compare every pair of ``job``'s documents that ``job.known`` does not already hold;
    ``kept``: where to keep each document as read (a :class:`Locator`'s ``kept``, in this
    process: the page then reads none of them again); ``reader``: what reads the documents
    (:class:`Reader`, in this process: a notebook's code and its functions' read once).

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
            read[doc] = (reader.read(texts[doc]) if reader is not None and reader.limits == limits
                         else normalise(texts[doc], where=True, **limits))
            fps[doc] = _pieces(read[doc].code, job.k, bp)
            if kept is not None:
                kept[(job.boilerplate, doc)] = (fps[doc], read[doc])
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
    todo = [ab for ab in job.pairs() if ab not in known]
    computed = all_overlaps({doc: fp(doc) for ab in todo for doc in ab}, todo) if todo else {}
    for a, b in job.pairs():
        found = known.get((a, b))
        if found is None:
            found = computed[(a, b)]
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
    >>> ra, rb = locate(_pieces(x.code, 10, None), _pieces(y.code, 10, None), x, y)
    >>> x.text[slice(*ra[0])], y.text[slice(*rb[0])]
    ('a = np.cross(w, [0, 0, 1]) * 2.0 + w[0]', 'c = np.cross(v, [0, 0, 1]) * 2.0 + v[0]')
    """
    shared = np.intersect1d(a.unique, b.unique, assume_unique=True)

    def spans(x: Print, doc: Normalised) -> list[tuple[int, int]]:
        if shared.size == 0 or x.positions.size == 0:
            return []
        ps = _unique(x.positions[_member(x.hashes, shared)])
        if ps.size == 0:
            return []
        breaks = np.flatnonzero(np.diff(ps) > x.k)
        starts = np.concatenate([ps[:1], ps[breaks + 1]])
        ends = np.minimum(np.concatenate([ps[breaks], ps[-1:]]) + x.k, len(doc.code))
        return doc.ranges(starts, ends)

    return spans(a, a_doc), spans(b, b_doc)


class Locator:
    """Where two documents of a group match, for the pairs the page shows side by side: each
    document read once, in this process, against the released code of its notebook, with the
    limits ``max_line_chars`` and ``max_code_chars``; ``kept``, the documents
    :func:`compare_group` read in this process with the same ``k`` and limits (not read again)."""

    def __init__(self, k: int, *, max_line_chars: int = _LINE, max_code_chars: int = _CODE, kept: dict | None = None):
        self.k = k
        self.limits = {"max_line_chars": max_line_chars, "max_code_chars": max_code_chars}
        self._read: dict[tuple[str, str], tuple[Print, Normalised]] = kept if kept is not None else {}

    def matches(self, released: str, a: tuple[str, str], b: tuple[str, str], common: np.ndarray | None = None):
        """``(ranges in a, ranges in b)`` for the documents ``a`` and ``b`` (``(id, text)`` each),
        the pieces in ``common`` (the group's: :func:`common_pieces`) left out as the released code is
        (:func:`locate`, as the comparison does)."""
        bp = boilerplate_hashes(released, self.k, **self.limits)
        found = []
        for doc, text in (a, b):
            if (released, doc) not in self._read:
                normal = normalise(text, where=True, **self.limits)
                self._read[(released, doc)] = (_pieces(normal.code, self.k, bp), normal)
            found.append(self._read[(released, doc)])
        (pa, na), (pb, nb) = found
        if common is not None and common.size:
            pa, pb = pa.without(common), pb.without(common)
        return locate(pa, pb, na, nb)


def part_at(whole: str, part: str) -> int | None:
    """Where ``part`` first starts a line of ``whole`` (a function's code in its notebook's), or
    ``None``.

    Examples
    --------
    >>> part_at("x = 1\\ndef f():\\n    return 1\\n", "def f():\\n    return 1"), part_at("adef f", "def f")
    (6, None)
    """
    at = whole.find(part)
    while at > 0 and whole[at - 1] != "\n":
        at = whole.find(part, at + 1)
    return None if at < 0 or not part else at


class Reader:
    """Documents read as :func:`compare_group` reads them (``normalise(text, where=True)`` with
    the limits ``max_line_chars`` and ``max_code_chars``), a notebook's code and the functions'
    code in it read once, in this process.

    ``parts`` is ``{a function's code: (its notebook's code, where it starts there)}``
    (:func:`part_at`). Reading a notebook's code reads its functions' too, from the notebook's
    tokens, instead of reading each function's text again: the very :class:`Normalised` that
    :func:`normalise` makes of it, because the function's stripped text is that stretch of the
    notebook's, and the tokeniser starts that stretch afresh and ends it in its root state (it
    says where: ``fresh``), so nothing around it changes a token of it. When that cannot be
    shown (a notebook with a limit reached, more than one block of text, a stretch the
    tokeniser did not start or end afresh), the function's text is read on its own.
    """

    def __init__(self, parts: dict[str, tuple[str, int]], *, max_line_chars: int = _LINE,
                 max_code_chars: int = _CODE):
        self.limits = {"max_line_chars": max_line_chars, "max_code_chars": max_code_chars}
        self.parts = parts
        self._children: dict[str, list[tuple[str, int]]] = {}
        for part, (whole, at) in parts.items():
            self._children.setdefault(whole, []).append((part, at))
        self._done: dict[str, Normalised] = {}
        self._read: set[str] = set()
        self.derived = 0  # functions read from their notebook's tokens

    def read(self, text: str) -> Normalised:
        """``normalise(text, where=True, **limits)``."""
        if text in self._done:
            return self._done.pop(text)
        whole = text if text in self._children else self.parts.get(text, (None, 0))[0]
        if whole is not None and whole not in self._read:
            self._read_whole(whole)
            if text in self._done:
                return self._done.pop(text)
        return normalise(text, where=True, **self.limits)

    def _read_whole(self, whole: str) -> None:
        self._read.add(whole)
        stripped = Stripped.of(whole)
        source = stripped.text
        skip: list[int] = []
        fresh: list[int] = []
        reached: list = []
        lines: list = []
        limits = self.limits
        doc = _read(whole, stripped, source, _tokens(source, skip, fresh), skip, limits["max_line_chars"],
                    limits["max_code_chars"], True, reached, lines)
        self._done[whole] = doc
        if (skip or doc.long_lines or doc.cut or reached[1] or reached[0] >= limits["max_code_chars"]
                or len(source) > _BLOCK):
            return  # a limit reached, or more than one block: each function is read on its own
        starts = [start for start, _, _ in lines]
        fresh_at = set(fresh)
        for part, at in self._children[whole]:
            if part != whole and part not in self._done:
                found = self._part(part, at, stripped, fresh_at, lines, starts)
                if found is not None:
                    self._done[part] = found
                    self.derived += 1

    def _part(self, part: str, at: int, whole: "Stripped", fresh: set[int], lines: list, starts: list[int]):
        """The reading of ``part`` (at ``at`` in the notebook's text) from the notebook's ``lines``
        as read (starting at ``starts`` in its stripped text), or ``None`` when it may not be the
        same."""
        import bisect

        mine = Stripped.of(part)
        i = int(np.searchsorted(whole.raw_start, at, side="right")) - 1
        if i < 0 or at >= whole.raw_end[i] or (not whole.kept[i] and at != whole.raw_start[i]):
            return None
        p = int(whole.at[i]) + (at - int(whole.raw_start[i]) if whole.kept[i] else 0)
        q = p + len(mine.text)
        source = whole.text
        if source[p:q] != mine.text or not (p == 0 or p in fresh):
            return None
        if not (q == len(source) or q in fresh or (source[q] == "\n" and q + 1 in fresh)):
            return None
        first, last = bisect.bisect_left(starts, p), bisect.bisect_left(starts, q)
        if first < last and not lines[first][1]:
            return None  # a bracket open or a dot before the function's first line: read it on its own
        doc = Normalised("", stripped=mine, text=part)
        full = _code(doc, [line for _, _, line in lines[first:last]], self.limits["max_code_chars"], True, shift=p)
        doc.cut = full > self.limits["max_code_chars"]
        return doc
