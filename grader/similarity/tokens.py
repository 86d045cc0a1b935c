"""Python code as the comparison reads it: Pygments' Python lexer's rules, in one pass of ``re``.

copydetect reads code with Pygments, and so did :func:`~grader.similarity.compare.normalise`;
but Pygments tries its rules one by one at every token, in Python, and that was half the time
of a run. What the comparison needs of a token is only what it becomes (:data:`KINDS`): nothing
(layout), a string, its own text, a builtin's name, or the letter that stands for a name. This
module replays the rules of Pygments' ``PythonLexer`` (2.x) that matter for that, on code with
comments and the contents of strings already taken out
(:func:`~grader.similarity.compare.strip_ignored`), with one compiled pattern per lexer state:
``re`` tries the alternatives in Pygments' order, in C. ``tests/similarity`` checks that the
documents read this way are Pygments' to the character on every sample answer, honest student
and reference the repository holds.

The states replayed: after ``def`` the next name is a function's (``F``), after ``class`` a
class's (``O``); in ``import a.b as c`` and ``from a.b import`` the module names and their dots
are names; ``match`` and ``case`` at a line's start (and ``case``'s ``_``) are keywords when
Pygments takes them for ones. A character no rule reads is its own text, as Pygments' error
token is.
"""

from __future__ import annotations

import keyword
import re

from pygments.unistring import xid_continue, xid_start

#: What a token becomes: layout (nothing), a string, its own text, a builtin's name (its own
#: text, unless it follows a dot), a name (``V``), a function's (``F``), a class's (``O``), a
#: decorator (``@V``).
LAYOUT, STRING, TEXT, FIXED, NAME, FUNCTION, CLASS, DECORATOR = "", "string", "text", "fixed", "V", "F", "O", "@V"
KINDS = (LAYOUT, STRING, TEXT, FIXED, NAME, FUNCTION, CLASS, DECORATOR)

_NAME = f"[{xid_start}][{xid_continue}]*"
_KEYWORDS = ("assert", "async", "await", "break", "continue", "del", "elif", "else", "except", "finally", "for",
             "global", "if", "lambda", "pass", "raise", "nonlocal", "return", "try", "while", "yield", "as", "with",
             "True", "False", "None")
_BUILTINS = ("__import__", "abs", "aiter", "all", "any", "bin", "bool", "bytearray", "breakpoint", "bytes", "callable",
             "chr", "classmethod", "compile", "complex", "delattr", "dict", "dir", "divmod", "enumerate", "eval",
             "filter", "float", "format", "frozendict", "frozenset", "getattr", "globals", "hasattr", "hash", "hex",
             "id", "input", "int", "isinstance", "issubclass", "iter", "len", "list", "locals", "map", "max",
             "memoryview", "min", "next", "object", "oct", "open", "ord", "pow", "print", "property", "range", "repr",
             "reversed", "round", "sentinel", "set", "setattr", "slice", "sorted", "staticmethod", "str", "sum",
             "super", "tuple", "type", "vars", "zip", "self", "Ellipsis", "NotImplemented", "cls")
_EXCEPTIONS = (
    "ArithmeticError", "AssertionError", "AttributeError", "BaseException", "BufferError", "BytesWarning",
    "DeprecationWarning", "EOFError", "EnvironmentError", "Exception", "FloatingPointError", "FutureWarning",
    "GeneratorExit", "IOError", "ImportError", "ImportWarning", "IndentationError", "IndexError", "KeyError",
    "KeyboardInterrupt", "LookupError", "MemoryError", "NameError", "NotImplementedError", "OSError",
    "OverflowError", "PendingDeprecationWarning", "ReferenceError", "ResourceWarning", "RuntimeError",
    "RuntimeWarning", "StopIteration", "SyntaxError", "SyntaxWarning", "SystemError", "SystemExit", "TabError",
    "TypeError", "UnboundLocalError", "UnicodeDecodeError", "UnicodeEncodeError", "UnicodeError",
    "UnicodeTranslateError", "UnicodeWarning", "UserWarning", "ValueError", "VMSError", "Warning", "WindowsError",
    "ZeroDivisionError", "BlockingIOError", "ChildProcessError", "ConnectionError", "BrokenPipeError",
    "ConnectionAbortedError", "ConnectionRefusedError", "ConnectionResetError", "FileExistsError",
    "FileNotFoundError", "InterruptedError", "IsADirectoryError", "NotADirectoryError", "PermissionError",
    "ProcessLookupError", "TimeoutError", "StopAsyncIteration", "ModuleNotFoundError", "RecursionError",
    "EncodingWarning")
_MAGIC_FUNCTIONS = (
    "__abs__", "__add__", "__aenter__", "__aexit__", "__aiter__", "__and__", "__anext__", "__await__", "__bool__",
    "__bytes__", "__call__", "__complex__", "__contains__", "__del__", "__delattr__", "__delete__", "__delitem__",
    "__dir__", "__divmod__", "__enter__", "__eq__", "__exit__", "__float__", "__floordiv__", "__format__", "__ge__",
    "__get__", "__getattr__", "__getattribute__", "__getitem__", "__gt__", "__hash__", "__iadd__", "__iand__",
    "__ifloordiv__", "__ilshift__", "__imatmul__", "__imod__", "__imul__", "__index__", "__init__",
    "__instancecheck__", "__int__", "__invert__", "__ior__", "__ipow__", "__irshift__", "__isub__", "__iter__",
    "__itruediv__", "__ixor__", "__le__", "__len__", "__length_hint__", "__lshift__", "__lt__", "__matmul__",
    "__missing__", "__mod__", "__mul__", "__ne__", "__neg__", "__new__", "__next__", "__or__", "__pos__", "__pow__",
    "__prepare__", "__radd__", "__rand__", "__rdivmod__", "__repr__", "__reversed__", "__rfloordiv__",
    "__rlshift__", "__rmatmul__", "__rmod__", "__rmul__", "__ror__", "__round__", "__rpow__", "__rrshift__",
    "__rshift__", "__rsub__", "__rtruediv__", "__rxor__", "__set__", "__setattr__", "__setitem__", "__str__",
    "__sub__", "__subclasscheck__", "__truediv__", "__xor__")
_MAGIC_VARIABLES = (
    "__annotations__", "__bases__", "__class__", "__closure__", "__code__", "__defaults__", "__dict__", "__doc__",
    "__file__", "__func__", "__globals__", "__kwdefaults__", "__module__", "__mro__", "__name__", "__objclass__",
    "__qualname__", "__self__", "__slots__", "__weakref__")


def _words(words) -> str:
    """An alternation of ``words``, the longest first (as Pygments' ``words`` matches them)."""
    return "|".join(re.escape(w) for w in sorted(words, key=len, reverse=True))


_SPACE = r"(?:\s|\\\s)+"
_SOFT_NOT = "|".join(k for k in keyword.kwlist if k[0].islower())
_NUMBER = (r"(?:\d(?:_?\d)*\.(?:\d(?:_?\d)*)?|(?:\d(?:_?\d)*)?\.\d(?:_?\d)*)(?:[eE][+-]?\d(?:_?\d)*)?"
           r"|\d(?:_?\d)*[eE][+-]?\d(?:_?\d)*j?|0[oO](?:_?[0-7])+|0[bB](?:_?[01])+|0[xX](?:_?[a-fA-F0-9])+"
           r"|\d(?:_?\d)*")

# The root state, in Pygments' order (its 'root', then 'expr'). Each group is a kind of token,
# or (def, class, from, import, soft) a keyword that changes the state.
_ROOT = re.compile(rf"""
    (?P<nl>\n)
  | (?P<comment>\#[^\n]*)
  | (?P<backslash>\\\n?)
  | (?P<keyword>(?:yield\ from|{_words(_KEYWORDS)})\b)
  | (?P<soft>(?m:^)[ \t]*(?:match|case)\b(?![ \t]*(?:[:,;=^&|@~)\]}}]|(?:{_SOFT_NOT})\b)))
  | (?P<lazy>(?m:^)lazy{_SPACE}(?:from|import)){_SPACE}
  | (?P<def>def){_SPACE}
  | (?P<class>class){_SPACE}
  | (?P<from>from){_SPACE}
  | (?P<import>import){_SPACE}
  | (?P<string>(?i:r[ft]|[ft]r|rb|br|[rubft])?'S')
  | (?P<open>(?i:r[ft]|[ft]r|rb|br|[rubft])?'(?:[^'\\\n]|\\[\s\S])*+'?)
  | (?P<space>[^\S\n]+)
  | (?P<number>{_NUMBER})
  | (?P<operator>!=|==|<<|>>|:=|[-~+/*%=<>&^|.]|[]{{}}:(),;[])
  | (?P<word>(?:in|is|and|or|not)\b)
  | (?P<fixed>(?<!\.)(?:{_words(_BUILTINS + _EXCEPTIONS)})\b)
  | (?P<magic>(?:{_words(_MAGIC_FUNCTIONS)})\b)
  | (?P<magicvar>(?:{_words(_MAGIC_VARIABLES)})\b)
""", re.VERBOSE)  # then a name (a decorator's, after an @), else one character: see tokens()
_KIND = {"nl": LAYOUT, "comment": LAYOUT, "backslash": LAYOUT, "keyword": TEXT, "string": STRING, "open": STRING, "space": LAYOUT,
         "number": TEXT, "operator": TEXT, "word": TEXT, "fixed": FIXED, "magic": FUNCTION, "magicvar": FIXED}
# The tokens most code is made of, read without trying every rule of the root state: a line
# break, spaces (not at a line's start, where `match` may follow), an operator (a dot not
# before a digit), a string, and a name of ASCII letters not followed by a quote (a string's
# prefix) or a character outside ASCII (a name goes on). A name is then what the root state
# would make of it (:data:`_WORD_KIND`), but for the words that change the state (`_SLOW`),
# which are read by the root state itself.
_FAST = re.compile(r"(?P<nl>\n)|(?P<space>[^\S\n]+)|(?P<word>[A-Za-z_][A-Za-z0-9_]*)"
                   r"|(?P<operator>!=|==|<<|>>|:=|[-~+/*%=<>&^|]|\.(?!\d)|[]{}:(),;[])|(?P<string>'S')")
_FAST_KIND = {"nl": LAYOUT, "space": LAYOUT, "operator": TEXT, "string": STRING}
_SLOW = frozenset({"yield", "match", "case", "lazy", "def", "class", "from", "import"})
_FIXED_WORDS = frozenset(_BUILTINS + _EXCEPTIONS)  # none of them in _WORD_KIND
#: What the root state makes of a whole name that is one of these words: a keyword or an
#: operator word its own text, a magic method's name a function's, a magic variable's fixed.
_WORD_KIND = {**dict.fromkeys(_MAGIC_VARIABLES, FIXED), **dict.fromkeys(_MAGIC_FUNCTIONS, FUNCTION),
              **dict.fromkeys(("in", "is", "and", "or", "not"), TEXT), **dict.fromkeys(_KEYWORDS, TEXT)}
_MAGIC_NAME = re.compile(rf"(?:{_words(_MAGIC_FUNCTIONS)})\b")  # after def, tried before any name
_CLASSNAME = re.compile(_NAME)
# After import: ` as `, a dot, a name, a comma, in that order; after from: ` import`, a dot,
# None, a name. A name is read by _CLASSNAME, between the rules before it and after it: the
# same order, and the names' pattern (most of this module's start-up) compiled once.
_IMPORT = re.compile(r"(?P<space>\s+)(?P<keyword>as)(?P<space2>\s+)|(?P<dot>\.)")
_IMPORT_AFTER_NAME = re.compile(r"(?P<space3>\s*)(?P<comma>,)(?P<space4>\s*)")
_FROM = re.compile(r"(?P<space>\s+)(?P<keyword>import)\b|(?P<dot>\.)|(?P<none>None)\b")
_SOFT_INNER = re.compile(r"(\s+)([^\n_]*)(_\b)")
_SPACE_AT = re.compile(_SPACE)


def tokens(source: str, pos: int = 0, end: int | None = None, fresh: list | None = None, spaces: bool = True):
    """``(start, kind, text)`` for each token of ``source[pos:end]`` (``end`` a line's end or
    the text's), ``kind`` one of :data:`KINDS`, as Pygments' Python lexer would read it;
    ``fresh``, when given, gets the position after each line break read in the root state, where
    reading starts again as it starts at the beginning of a text: nothing read before it changes
    how what follows it is read (:func:`grader.similarity.compare.Reader` reads a function's code
    from its notebook's that way); ``spaces=False``: the spaces between two tokens of a line are
    not given (what :func:`~grader.similarity.compare.normalise` skips anyway).

    Examples
    --------
    >>> [(k, t) for _, k, t in tokens("def f(x):\\nreturn len(x) + np.abs(x)\\n") if k]
    ... # doctest: +NORMALIZE_WHITESPACE
    [('text', 'def'), ('F', 'f'), ('text', '('), ('V', 'x'), ('text', ')'), ('text', ':'), ('text', 'return'),
     ('fixed', 'len'), ('text', '('), ('V', 'x'), ('text', ')'), ('text', '+'), ('V', 'np'), ('text', '.'),
     ('V', 'abs'), ('text', '('), ('V', 'x'), ('text', ')')]
    """
    end = len(source) if end is None else end
    match = _ROOT.match
    fast = _FAST.match
    kinds = _KIND
    while pos < end:
        f = fast(source, pos, end)
        if f is not None:
            group = f.lastgroup
            stop = f.end()
            if group == "word":
                word = f.group()
                after = source[stop] if stop < end else ""
                if word not in _SLOW and not (after and (after >= "\x80" or after in "'\"")):
                    kind = _WORD_KIND.get(word)
                    if kind is None:  # a builtin's name is fixed, unless after a dot; any other a name
                        kind = FIXED if word in _FIXED_WORDS and not (pos and source[pos - 1] == ".") else NAME
                    yield pos, kind, word
                    pos = stop
                    continue
            elif group != "space":
                yield pos, _FAST_KIND[group], f.group()
                if fresh is not None and group == "nl":
                    fresh.append(stop)
                pos = stop
                continue
            elif pos and source[pos - 1] != "\n":
                if spaces:
                    yield pos, LAYOUT, f.group()
                pos = stop
                continue
        m = match(source, pos, end)
        if m is None:  # the root state's last rules: a name (a decorator's, after an @), else one character
            at = pos + 1 if source[pos] == "@" else pos
            n = _CLASSNAME.match(source, at, end)
            if n is not None:
                yield pos, DECORATOR if at > pos else NAME, source[pos:n.end()]
                pos = n.end()
            else:
                yield pos, TEXT, source[pos]
                pos += 1
            continue
        group = m.lastgroup
        stop = m.end()
        if group in kinds:
            yield pos, kinds[group], m.group()
            pos = stop
            continue
        if group == "soft":
            word = m.group()
            start = stop - (5 if word.endswith("match") else 4)
            if start > pos:
                yield pos, LAYOUT, source[pos:start]
            yield start, TEXT, source[start:stop]
            pos = stop
            inner = _SOFT_INNER.match(source, pos, end)
            if inner:
                yield pos, LAYOUT, inner.group(1)
                yield from tokens(source, inner.start(2), inner.end(2))
                yield inner.start(3), TEXT, "_"
                pos = inner.end()
            continue
        # def, class, from, import: the keyword, the space after it, then a state of its own
        word_end = m.end(group)
        if group == "lazy":  # lazy import, lazy from: both keywords
            second = _SPACE_AT.match(source, pos + 4, end).end()
            yield pos, TEXT, "lazy"
            yield pos + 4, LAYOUT, source[pos + 4:second]
            pos = second
            group = "import" if source.startswith("import", pos) else "from"
        yield pos, TEXT, source[pos:word_end]
        yield word_end, LAYOUT, source[word_end:stop]
        pos = stop
        if group == "def":
            n = _MAGIC_NAME.match(source, pos, end) or _CLASSNAME.match(source, pos, end)
            if n:
                yield pos, FUNCTION, n.group()
                pos = n.end()
        elif group == "class":
            pos = yield from _classname(source, pos, end)
        else:
            pos = yield from _module(source, pos, end, _IMPORT if group == "import" else _FROM)


def _classname(source: str, pos: int, end: int):
    """After ``class``: characters that are not a name are errors (their own text) until one is,
    or a line ends."""
    while pos < end:
        n = _CLASSNAME.match(source, pos, end)
        if n:
            yield pos, CLASS, n.group()
            return n.end()
        if source[pos] == "\n":
            return pos
        yield pos, TEXT, source[pos]
        pos += 1
    return pos


def _module(source: str, pos: int, end: int, state: re.Pattern):
    """After ``import`` or ``from``: module names and their dots are names; ``as`` and ``,``
    (``import``) are their own text; ``import`` or ``None`` (``from``) ends it, as anything else does."""
    after_name = _IMPORT_AFTER_NAME if state is _IMPORT else None
    while pos < end:
        m = state.match(source, pos, end)
        if not m:
            n = _CLASSNAME.match(source, pos, end)
            if n:
                yield pos, NAME, n.group()
                pos = n.end()
                continue
            m = after_name.match(source, pos, end) if after_name is not None else None
            if not m:
                return pos
        for group, value in m.groupdict().items():
            if value:
                at = m.start(group)
                yield at, (LAYOUT if group.startswith("space") else NAME if group in ("dot", "name") else TEXT), value
        pos = m.end()
        if m.lastgroup in ("keyword", "none") and state is _FROM:
            return pos
    return pos
