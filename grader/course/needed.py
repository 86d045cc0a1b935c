"""Which of a submitted notebook's cells its graded run needs.

A graded run drops every output and calls the graded functions itself, on its own cases. So of
the cells the course hands out, the ones that only draw (``figure``), show (``try``) or check
(``check``, and ``checks``, which defines ``check``) do nothing for it, as long as the student
left them as they were handed out and they do not reach the student's code. Every other cell is
run: the setup and the given helpers, every answer, every cell the student wrote or changed, any
handed-out cell that defines a name one of those uses (``l1`` from a figure cell, say), and what
that one uses in turn.

Cells are left out only where the student's code is nothing but *plain* definitions
(``grader.course.purity``): functions that read nothing but their arguments, the numeric
libraries and other plain functions, so that a call can keep nothing for a later one, with
constants and library imports beside them. Anything else (a function that is not plain, a test
call or a print left at a cell's top level) could keep state between calls, read what a left-out
cell leaves in the libraries (SymPy's counters and caches, a file) or plant a callback a left-out
figure would call, in more ways than a reading could follow; then every cell runs. Among plain
definitions, a cell that hands a plain function an object a cell the run keeps holds (a plain
function may change its arguments) runs too, as does one that rebinds a name of the student's.

Nothing a student sends is trusted for this: a cell counts as handed out when its source is,
character for character, one of the released notebook's own (the checks cell: its code so, and
its public data but for the last digits, which depend on the machine that wrote it); its
metadata is not looked at.
When a student's cell cannot be read as Python (a magic, a shell line) or reaches names, or the
kernel's own state, in ways that cannot be seen in its text (``globals()``, ``eval``,
``getattr``, ``get_ipython``, ``sys``, frames, ``__main__``, IPython's history such as ``_`` and
``Out[3]``, which depends on what ran before), every cell is run.

Two differences are deliberate: a cell left out cannot spend the notebook's time budget or kill
its kernel (a function that hangs in a try cell costs its own task, not the cells after it), and
it takes no time and no memory, so code that reads the clock, or the process's own use of memory
and time (``/proc/self``), between cells reads less: such readings differ from run to run anyway.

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
import dataclasses
import functools
import re
import symtable
from dataclasses import dataclass

from exercises.spec import Exercise

from grader.course import cells, purity
from grader.layout import NOTEBOOKS_DIR

#: The roles of handed-out cells that a graded run needs only for the names they define.
NOT_NEEDED_ROLES = frozenset({"figure", "try", "check", "checks"})

#: Names and attributes through which code reaches a namespace, or a name, without writing the
#: name where it can be read: the namespaces themselves, frames, names built from strings, and
#: the modules that do these things.
DYNAMIC = frozenset({
    "globals", "locals", "vars", "dir", "eval", "exec", "get_ipython", "__import__", "import_module",
    "__main__", "__builtins__", "builtins", "_getframe", "currentframe", "f_globals", "f_locals",
    "f_back", "__globals__", "__dict__", "modules", "user_ns", "get_objects", "get_referrers", "run_cell",
    "run_line_magic", "run_cell_magic", "reload", "getattr", "setattr", "delattr", "hasattr",
    "__getattribute__", "attrgetter", "methodcaller", "resolve_name", "get_type_hints", "get_annotations",
    "importlib", "pkgutil", "inspect", "gc", "ctypes", "runpy", "pickle", "marshal", "dill", "shelve",
    "cloudpickle", "copyreg",
    # the kernel's own state: the interpreter's (the last error, the modules), the IPython shell's
    # (how many cells ran, every namespace), reached from sys, from IPython or from exit and quit
    "sys", "displayhook", "excepthook", "last_value", "last_type", "last_traceback", "last_exc", "shell",
    "_ip", "exit", "quit", "IPython", "InteractiveShell", "ipykernel", "matplotlib_inline", "traitlets",
    "execution_count", "prompt_count", "user_global_ns", "user_module", "history_manager",
    "__warningregistry__",
    # what a run leaves in the process that tells which cells ran: the sources of the cells run
    # (kept for tracebacks), the warnings shown once, the libraries' caches
    "linecache", "onceregistry", "_onceregistry", "cache_info", "print_cache",
    # frames, reached through an exception or a generator
    "__traceback__", "tb_frame", "tb_next", "f_builtins", "gi_frame", "cr_frame", "ag_frame", "traceback",
    # code that runs at another moment than the cell's: finalisers, threads, signals, callbacks that a
    # library calls (when it prints, warns, logs or meets a floating-point error), a function's code
    # replaced under it
    "__del__", "weakref", "threading", "_thread", "concurrent", "multiprocessing", "asyncio", "signal",
    "sched", "atexit", "logging", "faulthandler", "set_printoptions", "seterrcall", "set_string_function",
    "init_printing", "register", "addHandler", "mpl_connect", "showwarning", "formatwarning",
    "update_wrapper", "wraps", "__code__", "__setattr__", "__delattr__",
    # text or code run as code (the function type called on a compiled code object, timeit's
    # statements, a profiler's, a debugger's, doctest's), and library functions replaced (mock)
    "compile", "types", "FunctionType", "CodeType", "timeit", "cProfile", "profile", "pdb", "bdb", "code",
    "codeop", "doctest", "trace", "site", "imp", "zipimport", "mock", "unittest", "pytest", "MonkeyPatch",
    # what warnings a run has shown already (the registry of warnings shown once), read back
    "warnings", "redirect_stderr", "redirect_stdout", "stderr", "stdout", "dup2",
})
#: Of ``DYNAMIC``, the modules whose names are common words: as a variable (``code``, ``types``)
#: or an attribute (``np.trace(R)``, ``M.trace()``) they are the student's own, and the module
#: itself is caught where it is imported.
_COMMON_WORDS = frozenset({"code", "types", "profile", "site", "trace"})
_COMMON_ATTRIBUTES = frozenset({"trace"})

#: What a string may not hold (``"__ma" "in__"`` is one constant; a name built at run time needs
#: one of the ``DYNAMIC`` calls above).
_DYNAMIC_TEXT = ("__main__", "builtins", "__globals__", "f_globals", "__dict__", "_getframe", "__del__", "__code__",
                 "f_builtins", "tb_frame")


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
    #: the names among ``binds`` that only an import binds, with what they import
    #: (``("np", "numpy")``, ``("norm", "numpy.linalg:norm")``)
    imports: frozenset[tuple[str, str]] = frozenset()
    #: its top-level functions, with what they read when called (``purity``)
    definitions: purity.CellDefinitions | None = None
    #: the names it hands to a call: in an argument, or as what a method is called on
    passes: frozenset[str] = frozenset()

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
        binds = set()
        nodes = list(ast.walk(tree))  # walked once: a cell is read for every submission
        uses = {n.id for n in nodes if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Del)}  # del x
        uses |= {n.target.id for n in nodes if isinstance(n, ast.AugAssign) and isinstance(n.target, ast.Name)}
        only_imported = set()
        for sym in table.get_symbols():
            if sym.is_assigned() or sym.is_imported() or sym.is_namespace():
                binds.add(sym.get_name())
            if sym.is_imported() and not (sym.is_assigned() or sym.is_namespace()):
                only_imported.add(sym.get_name())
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
        if trusted:  # the course's own cells: a name the cell binds before it reads it is not a use
            uses &= _read_before_bound(tree.body, set())
        dynamic = not trusted and (_reaches_dynamically(nodes) or any(map(_HISTORY.fullmatch, uses)))
        imports = frozenset(pair for pair in _imported(tree) if pair[0] in only_imported)
        definitions = purity.read_cell(tree, table, nodes)
        if trusted:  # the course's own cells set attributes only of what they make (the checks cell's module)
            definitions = dataclasses.replace(definitions, sets_attributes=False)
        handed_on = set()
        for node in nodes:
            if isinstance(node, ast.Call):
                handed = node.args + [k.value for k in node.keywords]
                if isinstance(node.func, ast.Attribute):
                    handed.append(node.func.value)
                handed_on |= {n.id for arg in handed for n in ast.walk(arg) if isinstance(n, ast.Name)}
        if trusted:
            handed_on &= uses
        return cls(frozenset(binds), frozenset(uses), dynamic, imports, definitions, frozenset(handed_on))


def _imported(tree: ast.AST):
    """``(name, what)`` for each name an import in ``tree`` binds at the top level."""
    for node in tree.body if isinstance(tree, ast.Module) else []:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield (alias.asname, alias.name) if alias.asname else (alias.name.split(".")[0], alias.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            module = "." * node.level + (node.module or "")
            for alias in node.names:
                yield alias.asname or alias.name, f"{module}:{alias.name}"  # a member, perhaps not a module


def _read_before_bound(body: list[ast.stmt], bound: set[str]) -> set[str]:
    """The names that running the statements ``body`` may read before it has bound them, where
    ``bound`` holds the names bound for certain beforehand (and is updated with what ``body``
    binds for certain). Conservative: a branch, a loop or a ``try`` binds nothing for certain
    after it, a function's body reads its names when it is defined, and a name read in a nested
    scope that shares a name with a global counts as the global."""
    free = set()
    for stmt in body:
        if isinstance(stmt, (ast.If, ast.While)):
            free |= _loads(stmt.test) - bound
            free |= _read_before_bound(stmt.body, set(bound)) | _read_before_bound(stmt.orelse, set(bound))
        elif isinstance(stmt, (ast.For, ast.AsyncFor)):
            free |= (_loads(stmt.iter) | _loads(stmt.target)) - bound
            free |= _read_before_bound(stmt.body, bound | _stores(stmt.target))
            free |= _read_before_bound(stmt.orelse, set(bound))
        elif isinstance(stmt, (ast.With, ast.AsyncWith)):  # its body runs, in order, once
            for item in stmt.items:
                free |= _loads(item.context_expr) - bound
                if item.optional_vars is not None:
                    free |= _loads(item.optional_vars) - bound
                    bound |= _stores(item.optional_vars)
            free |= _read_before_bound(stmt.body, bound)
        elif isinstance(stmt, (ast.Try, ast.TryStar)):
            for part in (stmt.body, stmt.orelse, stmt.finalbody, *(h.body for h in stmt.handlers)):
                free |= _read_before_bound(part, set(bound))
            free |= {n for h in stmt.handlers if h.type is not None for n in _loads(h.type)} - bound
        elif isinstance(stmt, ast.Delete):
            free |= {n.id for t in stmt.targets for n in ast.walk(t) if isinstance(n, ast.Name)} - bound
            bound -= {t.id for t in stmt.targets if isinstance(t, ast.Name)}
        elif isinstance(stmt, ast.AugAssign):  # x += 1 reads x
            free |= (_loads(stmt) | _stores(stmt.target)) - bound
        elif isinstance(stmt, (ast.Assign, ast.AnnAssign)):
            free |= _loads(stmt) - bound
            if getattr(stmt, "value", None) is not None:
                targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
                bound |= {name for target in targets for name in _stores(target)}
        elif isinstance(stmt, (ast.Import, ast.ImportFrom)):
            bound |= {(alias.asname or alias.name).split(".")[0] for alias in stmt.names if alias.name != "*"}
        elif isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            free |= _loads(stmt) - bound
            bound.add(stmt.name)
        else:  # an expression, pass, return, raise, assert, global, ...
            free |= _loads(stmt) - bound
    return free


def _loads(node: ast.AST) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and not isinstance(n.ctx, ast.Store)}


def _stores(target: ast.AST) -> set[str]:
    """The names an assignment to ``target`` binds (``a, (b, *c)``; not ``a[i]`` or ``a.x``)."""
    if isinstance(target, ast.Name):
        return {target.id}
    if isinstance(target, (ast.Tuple, ast.List)):
        return {name for element in target.elts for name in _stores(element)}
    if isinstance(target, ast.Starred):
        return _stores(target.value)
    return set()


def _reaches_dynamically(nodes: list[ast.AST]) -> bool:
    """Whether a student's cell reaches names, the kernel's state or the libraries in ways a
    reading cannot follow; also when it sets an attribute anywhere (``np.cross = mine`` would run
    the student's code in the figures), builds a class with ``type(name, bases, namespace)``, or
    has a generator and cleans up (a generator's ``finally`` runs whenever it is collected)."""
    if any(isinstance(n, (ast.Yield, ast.YieldFrom, ast.Await)) for n in nodes) and any(
            isinstance(n, (ast.With, ast.AsyncWith)) or (isinstance(n, ast.Try) and n.finalbody) for n in nodes):
        return True
    for node in nodes:
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, (ast.Store, ast.Del)):
            return True
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "type" \
                and len(node.args) + len(node.keywords) != 1:
            return True
        if isinstance(node, ast.Name) and node.id in DYNAMIC and node.id not in _COMMON_WORDS:
            return True
        if isinstance(node, ast.Attribute) and node.attr in DYNAMIC and node.attr not in _COMMON_ATTRIBUTES:
            return True
        if isinstance(node, ast.alias) and (node.name.split(".")[0] in DYNAMIC or node.asname in DYNAMIC):
            return True
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in DYNAMIC:
            return True
        if isinstance(node, ast.Constant) and isinstance(node.value, (str, bytes)):
            text = node.value if isinstance(node.value, str) else node.value.decode("latin-1")
            if any(word in text for word in _DYNAMIC_TEXT):
                return True
    return False


def _only_imported(analyses: list[_Analysis]) -> dict[str, str]:
    """The names that only imports bind, in every cell that binds them, all of the same thing."""
    found: dict[str, set[str]] = {}
    for analysis in analyses:
        imported = dict(analysis.imports)
        for name in analysis.binds:
            found.setdefault(name, set()).add(imported.get(name, ""))  # "": bound otherwise
    return {name: next(iter(whats)) for name, whats in found.items() if len(whats) == 1 and "" not in whats}


def _as_released(source: str, optional: dict[str, _Analysis], notebook: str) -> str:
    """``source``, or the released checks cell's when ``source`` is that cell as another machine
    writes it (``jgrade release`` computes the public data where it runs; the last digits may differ)."""
    if source in optional:
        return source
    checks = _released_checks(notebook)
    if checks and source.partition("\n")[0] == checks.partition("\n")[0] \
            and abs(len(source) - len(checks)) < len(checks) // 10 and cells.same_checks(source, checks):
        return checks
    return source


@functools.lru_cache(maxsize=None)
def _released_checks(notebook: str) -> str | None:
    """The source of the released notebook's checks cell, if it has one."""
    try:
        nb = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
    except (OSError, ValueError):
        return None
    return next((c.source for c in nb.cells if c.cell_type == "code" and cells.role(c) == "checks"), None)


@functools.lru_cache(maxsize=None)
def _handed_out(notebook: str) -> dict[str, _Analysis]:
    """The analysis of each of the released notebook's code cells, by source (read once)."""
    _, every = _released(notebook)
    return {source: a for source in every if (a := _Analysis.of(source, trusted=True)) is not None}


@functools.lru_cache(maxsize=None)
def _course_imports(notebook: str) -> frozenset[tuple[str, str]]:
    """What the released notebook's own cells import (``("np", "numpy")``, ...)."""
    return frozenset(pair for a in _handed_out(notebook).values() for pair in a.imports)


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
    course_imports = _course_imports(exercise.name)
    tasks = {task.name for task in exercise.tasks}
    needed = set(tasks)
    students = set(tasks)  # the graded functions, and what the student's own code binds
    handed_out: list[_Analysis] = []  # the course's own cells that are run
    kept: list[_Analysis] = []  # every cell that is run
    students_cells: list[_Analysis] = []  # the cells the student wrote or changed
    left_out: dict[int, _Analysis] = {}
    for index, cell in enumerate(nb.cells):
        if cell.get("cell_type") != "code":
            continue
        if not isinstance(cell.get("source"), str):  # nbformat joins a list of lines: anything else is not read
            return frozenset()
        source = _as_released(cell.source, optional, exercise.name)
        if source in optional:
            left_out[index] = optional[source]
            continue
        analysis = _handed_out(exercise.name).get(cell.source) or _Analysis.of(cell.source, trusted=cell.source in released)
        if analysis is None or analysis.dynamic:
            return frozenset()
        needed |= analysis.uses
        kept.append(analysis)
        if cell.source in released:
            handed_out.append(analysis)
        else:  # an import the course's own cells make (numpy as np) is not the student's
            students |= analysis.binds - {name for name, what in analysis.imports if (name, what) in course_imports}
            students_cells.append(analysis)
    every = kept + list(left_out.values())
    imports = _only_imported(every)
    # what the course's own cells call may not hand the student's text back to them (a try cell
    # could give it to SymPy, which would run it)
    course_calls = frozenset().union(*(a.uses for a in handed_out + list(left_out.values())))
    plain = purity.plain_functions([a.definitions for a in every], imports, exposed=course_calls)
    unseen = plain | purity.library_names(imports)  # names through which no call keeps anything
    # The student's code must be nothing but plain definitions: a function that is not plain, or
    # a statement that runs (a test call, a print), could read what a left-out cell leaves in the
    # libraries (SymPy's counters and caches, a file, a registry) or plant a callback that a
    # left-out figure would call; then every cell runs.
    constants = set().union(*(a.definitions.constants for a in kept))
    if not all(a.definitions.only_definitions for a in students_cells) \
            or students - plain - constants - set(imports):
        return frozenset()

    def spread(names: set[str]) -> set[str]:
        # and what a handed-out cell that uses one of them binds (a helper that calls their
        # function, a value their function returned and may hold)
        names, changed = set(names), True
        while changed:
            changed = False
            for analysis in handed_out + list(left_out.values()):
                if analysis.uses & names and not analysis.binds <= names | unseen:
                    names |= analysis.binds - unseen
                    changed = True
        return names

    # what may keep state: the student's names but their plain functions (``purity``)
    reach = spread(students - plain)
    # what calls into the student's code at all: a call to a plain function changes nothing but
    # its arguments, which matters where they are objects that cells the run keeps hold
    calls_students = spread(students)

    def data(analysis: _Analysis) -> set[str]:  # what a cell binds, but the functions it defines and modules
        d = analysis.definitions
        return set(analysis.binds) - unseen - set(imports) - ({name for name, _ in d.functions} - d.other_binds)

    held = set().union(*(data(a) for a in kept))
    changed = True
    while changed:  # a left-out cell that defines a needed name is run, and what it uses is needed in turn
        changed = False
        for index, analysis in list(left_out.items()):
            # a cell that may call the student's code is run: their functions may keep state (a
            # cache, a counter, a list that grows), and the graded calls find what it left behind;
            # and so is a cell that rebinds a name of the student's: the object it held may be
            # freed then, and run the student's code as it goes
            if analysis.binds & (needed | students) or analysis.uses & reach \
                    or (analysis.uses & calls_students and analysis.passes & held):
                needed |= analysis.uses
                held |= data(analysis)
                del left_out[index]
                changed = True
    return frozenset(left_out)
