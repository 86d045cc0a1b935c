"""Which of a notebook's functions plainly keep nothing between calls.

A graded run may leave out a handed-out check or try cell that calls the student's code only if
the calls it makes change nothing the graded calls could meet. That is read here, on a rule
simple enough to be sure of, not clever enough to follow every way state can be kept: a function
is *plain* when, called, it reads no global name but the built-ins that keep nothing, the
numeric libraries' functions and constants (``np.linalg.norm``, ``np.pi``; not their random
generators, error state, print options or files), and other plain functions; declares nothing
``global`` or ``nonlocal``; sets no attribute; has no decorator and only constants as defaults.
Such a function can change only its arguments and its own locals. Anything else is not plain,
and the cells that call it run; so does every cell when any of the student's code sets an
attribute (``np.linalg.norm = mine`` would make a library function theirs).

Examples
--------
>>> import ast, symtable
>>> source = "def f(w):\\n    return np.cross(w, [0, 0, 1])\\nCALLS = []\\ndef g(w):\\n    CALLS.append(1)\\n    return f(w)"
>>> cell = read_cell(ast.parse(source), symtable.symtable(source, "<cell>", "exec"))
>>> sorted(plain_functions([cell], {"np": "numpy"}))
['f']
"""

from __future__ import annotations

import ast
import re
import symtable
from dataclasses import dataclass

#: The built-ins a plain function may call or read: they keep nothing and reach no namespace.
BUILTINS = frozenset({
    "abs", "all", "any", "bool", "callable", "complex", "dict", "divmod", "enumerate", "filter", "float",
    "frozenset", "int", "isinstance", "issubclass", "iter", "len", "list", "map", "max", "min", "next", "pow",
    "print", "range", "repr", "reversed", "round", "set", "slice", "sorted", "str", "sum", "tuple", "type", "zip",
    "True", "False", "None", "NotImplemented", "Ellipsis",
    "Exception", "ArithmeticError", "AssertionError", "FloatingPointError", "IndexError", "KeyError",
    "LookupError", "NotImplementedError", "OverflowError", "RuntimeError", "StopIteration", "TypeError",
    "ValueError", "ZeroDivisionError",
})

#: The libraries whose functions a plain function may call, by what they are imported as.
LIBRARIES = frozenset({"numpy", "sympy", "math", "cmath", "itertools", "functools"})

#: Names in a library that keep or reach state (random generators, error state, print options,
#: files, strings evaluated as code, plots, sympy's global switches): a plain function uses none.
STATEFUL = frozenset({
    "random", "seterr", "seterrcall", "seterrobj", "set_printoptions", "printoptions", "setbufsize",
    "set_string_function", "save", "savez", "savez_compressed", "savetxt", "load", "loadtxt", "genfromtxt",
    "fromfile", "tofile", "fromregex", "memmap", "DataSource", "lib", "ctypeslib", "testing", "f2py",
    "distutils", "core", "var", "init_printing", "init_session", "global_parameters", "sympify", "S",
    "parse_expr", "lambdify", "preview", "interactive", "plot", "plotting", "format", "format_map",
    # SymPy numbers its dummy symbols from a counter shared by the whole process
    "Dummy", "dummy_index", "srepr", "Wild", "uniquely_named_symbol", "numbered_symbols",
})

#: What a plain function may read from a library without calling it: constants and types.
CONSTANTS = frozenset({
    "pi", "e", "inf", "nan", "newaxis", "euler_gamma", "tau", "float64", "float32", "float16", "int64", "int32",
    "int16", "int8", "uint8", "intp", "complex128", "complex64", "bool_", "ndarray", "integer", "floating",
    "number", "generic", "I", "oo", "zoo", "E", "Matrix", "ImmutableMatrix", "Symbol", "Expr", "Basic",
    "Rational", "Integer", "Float", "sin", "cos", "tan", "exp", "log", "sqrt", "atan2", "asin", "acos", "sinh",
    "cosh", "tanh", "Abs", "sign", "re", "im", "conjugate", "Add", "Mul", "Pow", "r_", "c_", "norm", "det",
    "cross", "dot", "Zero", "One", "Half", "NegativeOne", "Infinity", "NaN", "true", "false", "EmptySet", "Reals",
})
_EXCEPTION = re.compile(r"[A-Z]\w*(Error|Exception|Warning)")

#: The attributes with two underscores a plain function may read.
_DUNDERS = frozenset({"__name__", "__qualname__", "__doc__"})


@dataclass(frozen=True)
class Reads:
    """The global names a function's body reads when it is called: ``names``, called, or the
    start of something called (``np`` in ``np.linalg.norm(x)``, ``f`` in ``f(x)``), and
    ``values``, ``(name, attribute)`` pairs read without a call (``("np", "pi")``; ``("TOL", "")``
    for a name read as it is)."""

    names: frozenset[str]
    values: frozenset[tuple[str, str]]


@dataclass(frozen=True)
class CellDefinitions:
    """A cell's top-level functions with what each reads (``None``: not plain, whatever it
    reads), the names the cell binds otherwise (an assignment, an import, a class, ``del``, a
    ``global`` in a function), and whether it sets an attribute anywhere."""

    functions: tuple[tuple[str, Reads | None], ...]
    other_binds: frozenset[str]
    sets_attributes: bool
    #: names the cell's top level binds to a value no code can change (``TOL = 1e-9``, a tuple of strings)
    constants: frozenset[str] = frozenset()


def read_cell(tree: ast.Module, table: symtable.SymbolTable) -> CellDefinitions:
    """What the top-level ``def`` statements of ``tree`` read; see :class:`CellDefinitions`.
    ``table``: the symbol table of the same source, which says which of a function's names are
    its own and which are the notebook's."""
    scopes = {(t.get_name(), t.get_lineno()): t for t in table.get_children() if t.get_type() == "function"}
    functions = tuple((node.name, _reads(node, scopes.get((node.name, node.lineno)))) for node in tree.body
                      if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)))
    defined = [name for name, _ in functions]
    constants, targets = set(), set()
    for node in tree.body:
        target = node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1 else getattr(node, "target", None)
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and isinstance(target, ast.Name) \
                and node.value is not None and _constant(node.value):
            constants.add(target.id)
            targets.add(id(target))
    other = set()
    for node in _outside_functions(tree):
        if id(node) in targets:
            continue
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            other.add(node.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            other |= {(alias.asname or alias.name).split(".")[0] for alias in node.names}
        elif isinstance(node, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node not in tree.body:
            other.add(node.name)  # a def inside a function or a branch: bound when that runs
        elif isinstance(node, ast.ClassDef):
            other.add(node.name)
    other |= {name for node in ast.walk(tree) if isinstance(node, ast.Global) for name in node.names}
    other |= {name for name in defined if defined.count(name) > 1}  # defined twice in one cell: rebound
    sets = any(isinstance(node, ast.Attribute) and isinstance(node.ctx, (ast.Store, ast.Del)) for node in ast.walk(tree))
    return CellDefinitions(functions, frozenset(other), sets, frozenset(constants))


def plain_functions(cells: list[CellDefinitions], imports: dict[str, str]) -> frozenset[str]:
    """The names, across ``cells`` (every code cell of a notebook that may run), bound only to
    plain functions. ``imports``: the names bound by nothing but imports, all of the same thing
    (``{"np": "numpy", "norm": "numpy.linalg.norm"}``); the ones from :data:`LIBRARIES` may be used."""
    if any(cell.sets_attributes for cell in cells):
        return frozenset()
    rebound = set().union(*(cell.other_binds for cell in cells))
    libraries = library_names(imports)
    reads: dict[str, list[Reads | None]] = {}
    for cell in cells:
        for name, read in cell.functions:
            reads.setdefault(name, []).append(read)
    plain = {name for name, found in reads.items() if name not in rebound and None not in found}
    defined = set(reads)
    constant = {name for cell in cells for name in cell.constants} - rebound - defined
    changed = True
    while changed:  # a function is plain only if what it calls is
        changed = False
        for name in list(plain):
            for read in reads[name]:
                if not all(n in plain or n in BUILTINS or n in libraries or n in constant for n in read.names) or not all(
                        n in plain or n in constant or (n in BUILTINS and not attribute)
                        or (n in libraries and (attribute in CONSTANTS or _EXCEPTION.fullmatch(attribute)))
                        or (n in BUILTINS and attribute in _DUNDERS) for n, attribute in read.values):
                    plain.discard(name)
                    changed = True
                    break
    return frozenset(plain)


def _outside_functions(tree: ast.Module):
    """The nodes of ``tree`` that run when the cell does: not the bodies of its functions and
    lambdas (their definitions, defaults and decorators included)."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            stack.extend(node.decorator_list + node.args.defaults + [d for d in node.args.kw_defaults if d])
        elif isinstance(node, ast.Lambda):
            stack.extend(node.args.defaults + [d for d in node.args.kw_defaults if d])
        else:
            stack.extend(ast.iter_child_nodes(node))


def library_names(imports: dict[str, str]) -> frozenset[str]:
    """Of ``imports`` (name -> what it imports), the names of :data:`LIBRARIES` and their public,
    stateless parts."""
    return frozenset(name for name, what in imports.items() if what.split(".")[0] in LIBRARIES
                     and not any(part in STATEFUL or part.startswith("_") for part in what.split(".")[1:]))


def _reads(function: ast.FunctionDef | ast.AsyncFunctionDef, scope: symtable.SymbolTable | None) -> Reads | None:
    """What ``function``'s body reads as globals when called; ``None`` when it breaks a rule.
    A name that is global in any of its scopes (a comprehension's, a function's inside it) counts
    as global wherever it is read."""
    args = function.args
    defaults = args.defaults + [d for d in args.kw_defaults if d]
    if scope is None or function.decorator_list or not all(_constant(d) or isinstance(d, ast.Name) for d in defaults):
        return None
    named_defaults = {d.id for d in defaults if isinstance(d, ast.Name)}  # tol=SINGULAR_TOL: must be constant too
    global_names, stack = set(), [scope]
    while stack:
        t = stack.pop()
        stack.extend(t.get_children())
        global_names |= {sym.get_name() for sym in t.get_symbols() if sym.is_global() or sym.is_declared_global()}
    nodes = [n for statement in function.body for n in ast.walk(statement)]  # its own annotations are read once, where it is defined
    parents = {id(child): parent for parent in nodes for child in ast.iter_child_nodes(parent)}
    for node in nodes:
        if isinstance(node, (ast.Global, ast.Nonlocal, ast.ClassDef)):
            return None
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) and (
                getattr(node, "decorator_list", None)
                or not all(_constant(d) for d in node.args.defaults + [d for d in node.args.kw_defaults if d])):
            return None
        if isinstance(node, (ast.Import, ast.ImportFrom)):  # only a library, imported where it is used
            modules = [node.module or ""] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            parts = [part for m in modules for part in m.split(".")[1:]] + (
                [a.name for a in node.names] if isinstance(node, ast.ImportFrom) else [])
            if getattr(node, "level", 0) or not all(m.split(".")[0] in LIBRARIES for m in modules) \
                    or any(part in STATEFUL or part.startswith("_") for part in parts):
                return None
        if isinstance(node, ast.Attribute):
            if isinstance(node.ctx, (ast.Store, ast.Del)) or (node.attr in STATEFUL and not _sympy_singleton(node, parents)):
                return None
            if node.attr.startswith("__") and node.attr not in _DUNDERS:
                return None
    names, values = set(named_defaults), set()
    for node in nodes:
        parent = parents.get(id(node))
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id in global_names \
                and isinstance(parent, ast.Attribute):
            chain, top = [parent.attr], parent
            while isinstance(parents.get(id(top)), ast.Attribute):
                top = parents[id(top)]
                chain.append(top.attr)
            if any(part.startswith("_") and part not in _DUNDERS for part in chain):
                return None
            above = parents.get(id(top))
            if isinstance(above, ast.Call) and above.func is top:
                names.add(node.id)
            else:
                values.add((node.id, chain[-1]))
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id in global_names:
            above = parents.get(id(node))
            if isinstance(above, ast.Call) and above.func is node:
                names.add(node.id)
            else:  # read, not called: a plain function, a built-in or a constant, never a library's object
                values.add((node.id, ""))
    return Reads(frozenset(names), frozenset(values))


def _sympy_singleton(node: ast.Attribute, parents: dict) -> bool:
    """``sp.S.Zero`` or ``sp.S(0)``: SymPy's singletons, not ``sp.S(text)``, which evaluates text as code."""
    if node.attr != "S":
        return False
    above = parents.get(id(node))
    if isinstance(above, ast.Attribute):
        return True
    return isinstance(above, ast.Call) and above.func is node and not above.keywords and all(
        isinstance(a, ast.Constant) and isinstance(a.value, (int, float)) for a in above.args)


def _constant(node: ast.AST) -> bool:
    """A value no code can change: a number, a string, ``None``, a tuple of them, arithmetic on them."""
    if isinstance(node, ast.Constant):
        return True
    if isinstance(node, ast.UnaryOp):
        return _constant(node.operand)
    if isinstance(node, ast.BinOp):
        return _constant(node.left) and _constant(node.right)
    return isinstance(node, ast.Tuple) and all(_constant(e) for e in node.elts)
