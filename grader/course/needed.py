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
that cannot be seen in its text (``globals()``, ``eval``, ``getattr``, ``get_ipython``, frames,
``__main__``, IPython's history such as ``_`` and ``Out[3]``, which depends on what ran before),
every cell is run. Where the student's functions may keep state between calls (a ``global``, a
list as a default argument, a cache, a random generator), the cells that call them are run too,
so that the graded calls find what they would have found.

One difference is deliberate: a cell left out cannot spend the notebook's time budget or kill
its kernel. A function that hangs in a try cell costs its own task, not the cells after it.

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
})
#: What a string may not hold (``"__ma" "in__"`` is one constant; a name built at run time needs
#: one of the ``DYNAMIC`` calls above).
_DYNAMIC_TEXT = ("__main__", "builtins", "__globals__", "f_globals", "__dict__", "_getframe")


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
    #: calling what it defines may leave state behind (``_keeps_state``); False for trusted cells
    keeps_state: bool = False
    #: the names among ``binds`` that only an import binds (a module, or a library's function)
    imports: frozenset[str] = frozenset()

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
        uses = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Del)}  # del x
        uses |= {n.target.id for n in ast.walk(tree) if isinstance(n, ast.AugAssign) and isinstance(n.target, ast.Name)}
        imports = set()
        for sym in table.get_symbols():
            if sym.is_assigned() or sym.is_imported() or sym.is_namespace():
                binds.add(sym.get_name())
            if sym.is_imported() and not (sym.is_assigned() or sym.is_namespace()):
                imports.add(sym.get_name())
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
        dynamic = not trusted and (_reaches_dynamically(tree) or any(map(_HISTORY.fullmatch, uses)))
        return cls(frozenset(binds), frozenset(uses), dynamic, not trusted and _keeps_state(tree, table),
                   frozenset(imports))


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


def _reaches_dynamically(tree: ast.AST) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in DYNAMIC:
            return True
        if isinstance(node, ast.Attribute) and node.attr in DYNAMIC:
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


def _keeps_state(tree: ast.AST, table: symtable.SymbolTable) -> bool:
    """Whether calling the functions ``tree`` defines may leave something behind that a later call
    sees: a ``global`` or ``nonlocal``, a default argument that is a new object (a list that
    grows), a write into anything but the call's own locals (its arguments' objects, a global's or
    a closure's items or attributes), a method called on a global or a closure's variable
    (``cache.append``), ``next`` on one, a global handed to code that may write into it, a
    parameter's object changed in place (``w += 1``, ``w.fill(0)``), a decorator, or the random
    generators. Conservative: a pure function
    may be taken for one that keeps state, never the other way round."""
    scopes = {}
    stack = [table]
    while stack:
        t = stack.pop()
        stack.extend(t.get_children())
        if t.get_type() == "function":
            scopes.setdefault((t.get_name(), t.get_lineno()), t)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Global, ast.Nonlocal)):
            return True
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.decorator_list:
            return True  # a decorator may wrap the function in anything (a cache, a counter)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            defaults = node.args.defaults + [d for d in node.args.kw_defaults if d is not None]
            if not all(_constant(d) or isinstance(d, ast.Name) for d in defaults):
                return True
            scope = scopes.get(("lambda" if isinstance(node, ast.Lambda) else node.name, node.lineno))
            if scope is None or _function_keeps_state(node, scope):
                return True
    return False


def _function_keeps_state(node, scope: symtable.SymbolTable) -> bool:
    # names that outlive a call: globals, and the closure's variables of the function itself (a
    # comprehension's free variables are the function's own locals); and the parameters
    # (a function defined inside is read on its own, with its own parameters and closure)
    lasting = {sym.get_name() for sym in scope.get_symbols() if sym.is_free()}
    stack = [scope]
    while stack:
        t = stack.pop()
        stack.extend(child for child in t.get_children() if child.get_name() in _COMPREHENSIONS)
        lasting |= {sym.get_name() for sym in t.get_symbols() if sym.is_global() or sym.is_declared_global()}
    args = node.args
    parameters = {a.arg for a in args.posonlyargs + args.args + args.kwonlyargs + [args.vararg, args.kwarg] if a}
    positional = args.posonlyargs + args.args
    for arg, default in zip(positional[len(positional) - len(args.defaults):], args.defaults):
        if isinstance(default, ast.Name):  # a global object, shared by every call
            lasting.add(arg.arg)
    for arg, default in zip(args.kwonlyargs, args.kw_defaults):
        if isinstance(default, ast.Name):
            lasting.add(arg.arg)

    def base_name(expr):
        while isinstance(expr, (ast.Subscript, ast.Attribute)):
            expr = expr.value
        return expr.id if isinstance(expr, ast.Name) else None

    for inner in _own_nodes(node):
        if isinstance(inner, (ast.Subscript, ast.Attribute)) and isinstance(inner.ctx, (ast.Store, ast.Del)):
            name = base_name(inner.value)
            if name is None or name in lasting or name in parameters:
                return True  # into an object the call did not make
        if isinstance(inner, ast.AugAssign) and isinstance(inner.target, ast.Name) and inner.target.id in parameters:
            return True  # w += 1 writes into an array or a list the caller handed over
        if isinstance(inner, ast.Call):
            func = inner.func
            if isinstance(func, ast.Name) and func.id == "next" and inner.args \
                    and base_name(inner.args[0]) in lasting | {None}:
                return True  # a lasting iterator moves on
            if isinstance(func, ast.Attribute):
                chain, base = [func.attr], func.value
                while isinstance(base, ast.Attribute):
                    chain.append(base.attr)
                    base = base.value
                if "random" in chain or (isinstance(base, ast.Name) and base.id in ("random", "rng")):
                    return True
                if len(chain) == 1 and isinstance(base, ast.Name) and base.id in lasting \
                        and not _MODULE_LIKE.fullmatch(base.id):
                    return True  # a method of a lasting object (cache.append)
                if len(chain) == 1 and isinstance(base, ast.Name) and base.id in parameters and func.attr in _MUTATORS:
                    return True  # w.fill(0): into the caller's object, which may be a global
            if _passes_lasting(inner, lasting, base_name):
                return True  # helper(cache), list.append(cache, w): the callee may write into it
    return False


_COMPREHENSIONS = frozenset({"listcomp", "setcomp", "dictcomp", "genexpr"})


def _own_nodes(function):
    """The nodes of ``function``'s body, its arguments' and its comprehensions', but not those of
    the functions, lambdas and classes defined inside it."""
    stack = [function.body] if isinstance(function, ast.Lambda) else list(function.body)
    while stack:
        node = stack.pop()
        yield node
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            stack.extend(ast.iter_child_nodes(node))


def _passes_lasting(call: ast.Call, lasting: set[str], base_name) -> bool:
    """Whether ``call`` hands a lasting object (not a module) to code that may write into it:
    anything but a built-in that only reads, or a numeric library's function that writes into no
    argument (``np.copyto`` and ``out=`` do)."""
    func = call.func
    if isinstance(func, ast.Name) and func.id in _READS_ONLY:
        return False
    if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Constant):  # ", ".join(names)
        return False
    if isinstance(func, ast.Attribute):
        base = func.value
        while isinstance(base, ast.Attribute):
            base = base.value
        if isinstance(base, ast.Name) and _NUMERIC.fullmatch(base.id) and func.attr not in _NUMPY_WRITES \
                and not any(keyword.arg == "out" for keyword in call.keywords):
            return False
    values = [a.value if isinstance(a, ast.Starred) else a for a in call.args] + [k.value for k in call.keywords]
    return any(base_name(value) in lasting and not _MODULE_LIKE.fullmatch(base_name(value)) for value in values)


#: The methods of lists, dicts, sets and arrays that change the object they are called on.
_MUTATORS = frozenset({
    "append", "extend", "insert", "pop", "remove", "clear", "sort", "reverse", "update", "setdefault",
    "popitem", "add", "discard", "difference_update", "intersection_update", "symmetric_difference_update",
    "fill", "resize", "put", "itemset", "setfield", "setflags", "partition", "byteswap", "__setitem__",
    "__delitem__", "__iadd__", "__isub__", "__imul__", "__itruediv__", "__imatmul__",
})
#: Built-ins that read their arguments and write into none of them.
_READS_ONLY = frozenset({
    "abs", "all", "any", "bool", "callable", "complex", "dict", "divmod", "enumerate", "filter", "float",
    "format", "frozenset", "hash", "id", "int", "isinstance", "issubclass", "iter", "len", "list", "map",
    "max", "min", "pow", "print", "range", "repr", "reversed", "round", "set", "sorted", "str", "sum",
    "tuple", "type", "zip",
})
#: The numeric libraries, as the notebooks name them, and their functions that write into an argument.
_NUMERIC = re.compile(r"np|sp|math|cmath|numpy|sympy|mpmath|scipy|la|linalg")
_NUMPY_WRITES = frozenset({"copyto", "put", "place", "putmask", "fill_diagonal", "put_along_axis", "at",
                           "shuffle", "seterr", "setflags"})


#: The names the notebooks give the libraries (``np.cos``, ``sp.Matrix``), and the built-in types
#: (``dict.fromkeys``): calling a function of one leaves nothing behind (the random generators
#: are caught by name).
_MODULE_LIKE = re.compile(r"np|sp|plt|math|cmath|numpy|sympy|mpmath|scipy|la|linalg|itertools|functools|operator"
                          r"|dict|list|set|frozenset|tuple|str|bytes|int|float|complex|bool|range|object")


def _constant(node) -> bool:
    if isinstance(node, ast.Constant):
        return True
    if isinstance(node, ast.UnaryOp) and isinstance(node.operand, ast.Constant):
        return True
    if isinstance(node, ast.Tuple):
        return all(_constant(e) for e in node.elts)
    if isinstance(node, ast.Attribute):  # np.pi
        return isinstance(node.value, ast.Name)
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
    tasks = {task.name for task in exercise.tasks}
    needed = set(tasks)
    students = set(tasks)  # what the student's own code defines, and the graded functions
    keeps_state = False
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
        if cell.source not in released:
            students |= analysis.binds - analysis.imports
            keeps_state |= analysis.keeps_state
    changed = True
    while changed:  # a left-out cell that defines a needed name is run, and what it uses is needed in turn
        changed = False
        for index, analysis in list(left_out.items()):
            # where the student's code may keep state, a cell that calls it (a check, a try) is run
            # too: what the call leaves behind is what the graded calls would find
            if analysis.binds & needed or (keeps_state and analysis.uses & students):
                needed |= analysis.uses
                del left_out[index]
                changed = True
    return frozenset(left_out)
