"""Which of a submitted notebook's cells its graded run needs.

A graded run drops every output and calls the graded functions itself, on its own cases. So of
the cells the course hands out, the ones that only draw (``figure``), show (``try``) or check
(``check``, and ``checks``, which defines ``check``) do nothing for it, as long as the student
left them as they were handed out and nothing the run keeps uses a name they define. Every
other cell is run: the setup and the given helpers, every answer, every cell the student wrote
or changed, and any handed-out cell that defines a name one of those uses (``l1`` from a figure
cell, say), and what that one uses in turn.

Nothing a student sends is trusted for this: a cell counts as handed out when its source is,
character for character, one of the released notebook's own; its metadata is not looked at.
When a student's cell cannot be read as Python (a magic, a shell line) or reaches names in ways
that cannot be seen in its text (``globals()``, ``eval``, ``get_ipython``, frames, ``__main__``,
IPython's history such as ``_`` and ``Out[3]``, which depends on what ran before), every cell
is run. Skipping a cell can only ever cost a student what their own code depends on
in a way hidden from this reading, and they could have deleted the cell themselves.

Examples
--------
>>> cell = _Analysis.of("l2 = 0.6\\ndef tip(q):\\n    return l1 * q + l2", trusted=False)
>>> sorted(cell.binds), sorted(cell.uses)
(['l2', 'tip'], ['l1', 'l2'])
>>> _Analysis.of("x = globals()['l1']", trusted=False).dynamic
True
"""

from __future__ import annotations

import ast
import functools
import re
import symtable
from dataclasses import dataclass

from exercises.spec import Exercise

from grader.course import cells
from grader.layout import NOTEBOOKS_DIR

#: The roles of handed-out cells that a graded run needs only for the names they define.
NOT_NEEDED_ROLES = frozenset({"figure", "try", "check", "checks"})

#: Names and attributes through which code reaches a namespace without naming what it takes.
DYNAMIC = frozenset({
    "globals", "locals", "vars", "eval", "exec", "get_ipython", "__import__", "import_module",
    "__main__", "__builtins__", "builtins", "_getframe", "currentframe", "f_globals", "f_locals",
    "f_back", "__globals__", "__dict__", "modules", "user_ns", "get_objects", "get_referrers", "run_cell",
    "run_line_magic", "run_cell_magic", "reload",
})


#: IPython's output and input history (``_``, ``__``, ``Out[3]``, ``_3``, ``_i3``, ...): what they
#: hold depends on which cells ran, and in which order.
_HISTORY = re.compile(r"_{1,3}|_i{1,3}|_i?\d+|In|Out|_oh|_ih|_dh|_exit_code")


@dataclass(frozen=True)
class _Analysis:
    """What one cell's code binds at the notebook's top level, what global names it uses (its
    functions' and classes' bodies included), and whether it reaches names dynamically."""

    binds: frozenset[str]
    uses: frozenset[str]
    dynamic: bool

    @classmethod
    def of(cls, source: str, *, trusted: bool) -> _Analysis | None:
        """The analysis of ``source``; ``None`` when it is not Python. ``trusted`` (the course's
        own cells): IPython's line magics are left out of the reading, and ``dynamic`` is False."""
        if trusted:
            source = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
        for attempt in range(3):
            try:
                tree = ast.parse(source)
                table = symtable.symtable(source, "<cell>", "exec")
                break
            except (SyntaxError, ValueError, RecursionError, MemoryError):
                return None
            except SystemError:  # CPython 3.11: another thread parsed at the same moment; try again
                if attempt == 2:
                    return None  # not read: the cell counts as one that may use anything
        binds, uses = set(), set()
        for sym in table.get_symbols():
            if sym.is_assigned() or sym.is_imported() or sym.is_namespace():
                binds.add(sym.get_name())
            if sym.is_referenced():
                uses.add(sym.get_name())
        stack = list(table.get_children())
        while stack:
            inner = stack.pop()
            stack.extend(inner.get_children())
            for sym in inner.get_symbols():
                if sym.is_global() and sym.is_referenced():
                    uses.add(sym.get_name())
                if sym.is_declared_global() and sym.is_assigned():
                    binds.add(sym.get_name())
        dynamic = not trusted and (_reaches_dynamically(tree) or any(map(_HISTORY.fullmatch, uses)))
        return cls(frozenset(binds), frozenset(uses), dynamic)


def _reaches_dynamically(tree: ast.AST) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in DYNAMIC:
            return True
        if isinstance(node, ast.Attribute) and node.attr in DYNAMIC:
            return True
        if isinstance(node, ast.alias) and (node.name.split(".")[0] in DYNAMIC or node.asname in DYNAMIC):
            return True
        if isinstance(node, ast.Constant) and isinstance(node.value, (str, bytes)):
            text = node.value if isinstance(node.value, str) else node.value.decode("latin-1")
            if "__main__" in text or "builtins" in text:
                return True
    return False


@functools.lru_cache(maxsize=None)
def _released(notebook: str) -> tuple[dict[str, _Analysis], frozenset[str]]:
    """The released notebook's cells a graded run may leave out (source -> analysis), and the
    sources of all its code cells. Empty when the released notebook is not here."""
    path = NOTEBOOKS_DIR / f"{notebook}.ipynb"
    try:
        nb = cells.read(path)
    except (OSError, ValueError):
        return {}, frozenset()
    optional, every = {}, set()
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        every.add(cell.source)
        if cells.role(cell) in NOT_NEEDED_ROLES:
            analysis = _Analysis.of(cell.source, trusted=True)
            if analysis is not None:
                optional[cell.source] = analysis
    return optional, frozenset(every)


def not_needed(nb, exercise: Exercise) -> frozenset[int]:
    """The indices of ``nb``'s code cells a graded run of ``exercise`` can leave out.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The submission, as loaded (nothing in it trusted).
    exercise : exercises.spec.Exercise
        The notebook it was identified as.

    Returns
    -------
    frozenset of int
        Cell indices (0-based, into ``nb.cells``); empty when every cell must run.
    """
    optional, released = _released(exercise.name)
    if not optional:
        return frozenset()
    needed = {task.name for task in exercise.tasks}
    left_out: dict[int, _Analysis] = {}
    for index, cell in enumerate(nb.cells):
        if cell.get("cell_type") != "code":
            continue
        if not isinstance(cell.get("source"), str):  # nbformat joins a list of lines: anything else is not read
            return frozenset()
        if cell.source in optional:
            left_out[index] = optional[cell.source]
            continue
        analysis = _Analysis.of(cell.source, trusted=cell.source in released)
        if analysis is None or analysis.dynamic:
            return frozenset()
        needed |= analysis.uses
    changed = True
    while changed:  # a left-out cell that defines a needed name is run, and what it uses is needed in turn
        changed = False
        for index, analysis in list(left_out.items()):
            if analysis.binds & needed:
                needed |= analysis.uses
                del left_out[index]
                changed = True
    return frozenset(left_out)
