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
    "set_string_function", "save", "savez", "dump", "savez_compressed", "savetxt", "load", "loadtxt", "genfromtxt",
    "fromfile", "tofile", "fromregex", "memmap", "DataSource", "lib", "ctypeslib", "testing", "f2py",
    "distutils", "core", "var", "init_printing", "init_session", "global_parameters", "sympify", "S",
    "parse_expr", "lambdify", "preview", "interactive", "plot", "plotting", "format", "format_map",
    # SymPy numbers its dummy symbols from a counter shared by the whole process
    "Dummy", "dummy_index", "srepr", "Wild", "uniquely_named_symbol", "numbered_symbols",
    # and what sets attributes for the caller
    "update_wrapper", "wraps",
    # SymPy's assumptions, kept on classes and shared by every instance
    "default_assumptions", "assumptions0",
})

#: Of ``CONSTANTS``, the numbers: a plain function may keep them anywhere.
NUMBERS = frozenset({"pi", "e", "inf", "nan", "newaxis", "euler_gamma", "tau", "I", "oo", "zoo", "E", "Zero", "One",
                     "Half", "NegativeOne", "Infinity", "NaN", "true", "false"})

#: What a plain function may read from a library without calling it: constants and types.
CONSTANTS = frozenset({
    "pi", "e", "inf", "nan", "newaxis", "euler_gamma", "tau", "float64", "float32", "float16", "int64", "int32",
    "int16", "int8", "uint8", "intp", "complex128", "complex64", "bool_", "ndarray", "integer", "floating",
    "number", "generic", "I", "oo", "zoo", "E", "Matrix", "ImmutableMatrix", "Symbol", "Expr", "Basic",
    "Rational", "Integer", "Float", "sin", "cos", "tan", "exp", "log", "sqrt", "atan2", "asin", "acos", "sinh",
    "cosh", "tanh", "Abs", "sign", "re", "im", "conjugate", "Add", "Mul", "Pow", "r_", "c_", "norm", "det",
    "cross", "dot", "default_sort_key", "Zero", "One", "Half", "NegativeOne", "Infinity", "NaN", "true", "false", "EmptySet", "Reals",
})
_EXCEPTION = re.compile(r"[A-Z]\w*(Error|Exception|Warning)")

#: The attributes with two underscores a plain function may read.
_DUNDERS = frozenset({"__name__", "__qualname__"})
#: The parts of a library a plain function may reach through (``np.linalg.norm``).
SUBMODULES = frozenset({"linalg", "fft", "emath"})
#: The modules a plain function may import for itself: they hold nothing that changes.
LOCAL_IMPORTS = frozenset({"math", "cmath", "itertools", "functools"})


@dataclass(frozen=True)
class Reads:
    """The global names a function's body reads when it is called, each as ``(name, attributes,
    called)``: ``("np", ("linalg", "norm"), True)`` for ``np.linalg.norm(x)``, ``("np", ("pi",),
    False)`` for ``np.pi``, ``("f", (), True)`` for ``f(x)``, ``("TOL", (), False)`` for ``TOL``."""

    chains: frozenset[tuple[str, tuple[str, ...], bool]]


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
    #: the cell does nothing but define: every top-level statement is a ``def``, an import of a
    #: library, a constant or a docstring (no test call, no print, no loop)
    only_definitions: bool = False


def read_cell(tree: ast.Module, table: symtable.SymbolTable, nodes: list[ast.AST] | None = None) -> CellDefinitions:
    """What the top-level ``def`` statements of ``tree`` read; see :class:`CellDefinitions`.
    ``table``: the symbol table of the same source, which says which of a function's names are
    its own and which are the notebook's; ``nodes``: every node of ``tree``, when already walked."""
    nodes = list(ast.walk(tree)) if nodes is None else nodes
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
        elif isinstance(node, (ast.MatchAs, ast.MatchStar)) and node.name:  # case skew:
            other.add(node.name)
        elif isinstance(node, ast.MatchMapping) and node.rest:
            other.add(node.rest)
        elif isinstance(node, ast.ExceptHandler) and node.name:  # except E as skew
            other.add(node.name)
        elif isinstance(node, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node not in tree.body:
            other.add(node.name)  # a def inside a function or a branch: bound when that runs
        elif isinstance(node, ast.ClassDef):
            other.add(node.name)
    other |= {name for node in nodes if isinstance(node, ast.Global) for name in node.names}
    other |= {name for name in defined if defined.count(name) > 1}  # defined twice in one cell: rebound
    sets = any(isinstance(node, ast.Attribute) and isinstance(node.ctx, (ast.Store, ast.Del)) for node in nodes)
    return CellDefinitions(functions, frozenset(other), sets, frozenset(constants),
                           all(_a_definition(node, targets) for node in tree.body))


def _a_definition(node: ast.stmt, constant_targets: set[int]) -> bool:
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):  # its annotations run where it is defined
        args = node.args
        annotations = [a.annotation for a in args.posonlyargs + args.args + args.kwonlyargs + [args.vararg, args.kwarg]
                       if a is not None and a.annotation is not None] + ([node.returns] if node.returns else [])
        return all(_type_expression(a) for a in annotations)
    if isinstance(node, ast.Pass):
        return True
    if isinstance(node, ast.Expr):
        return isinstance(node.value, ast.Constant)  # a docstring
    if isinstance(node, (ast.Assign, ast.AnnAssign)):
        targets = node.targets if isinstance(node, ast.Assign) else [node.target]
        return all(id(t) in constant_targets for t in targets) and (
            not isinstance(node, ast.AnnAssign) or _type_expression(node.annotation))
    if isinstance(node, ast.Import):
        return all(a.name.split(".")[0] in LIBRARIES | LOCAL_IMPORTS for a in node.names)
    if isinstance(node, ast.ImportFrom):
        return not node.level and (node.module or "").split(".")[0] in LIBRARIES | LOCAL_IMPORTS | {"__future__"}
    return False


def plain_functions(cells: list[CellDefinitions], imports: dict[str, str]) -> frozenset[str]:
    """The names, across ``cells`` (every code cell of a notebook that may run), bound only to
    plain functions. ``imports``: the names bound by nothing but imports, all of the same thing
    (``{"np": "numpy", "norm": "numpy.linalg:norm"}``); the ones from :data:`LIBRARIES` may be used."""
    if any(cell.sets_attributes for cell in cells):
        return frozenset()
    rebound = set().union(*(cell.other_binds for cell in cells))
    modules, members = _library_modules(imports), _library_members(imports)
    reads: dict[str, list[Reads | None]] = {}
    for cell in cells:
        for name, read in cell.functions:
            reads.setdefault(name, []).append(read)
    plain = {name for name, found in reads.items() if name not in rebound and None not in found}
    constant = {name for cell in cells for name in cell.constants} - rebound - set(reads)

    def allowed(root: str, parts: tuple[str, ...], called: bool) -> bool:
        if root in plain:  # a plain function, called, handed on, or its name read
            return not parts or parts in (("__name__",), ("__qualname__",))
        if root in constant:  # a number, a string or a tuple of them: nothing to change
            return True
        if root in BUILTINS:  # float, float.fromhex(...), int.__name__
            return not parts or (len(parts) == 1 and (called or parts[0] in _DUNDERS))
        if root in members:  # norm(x), pi: a library's function, called, or one of its constants
            return not parts and (called or members[root] in CONSTANTS)
        if root in modules and parts:  # np.linalg.norm(x), np.pi, sp.S.Zero; never np itself, nor np.typecodes
            inner, last = parts[:-1], parts[-1]
            if inner == ("S",):
                return last in CONSTANTS
            if not called and _EXCEPTION.fullmatch(last):  # except sp.polys.polyerrors.PolynomialError
                return True
            # through a part of the library, or a class of it (sp.Matrix.hstack(...), sp.Mul.make_args(...))
            return all(p in SUBMODULES or p in CONSTANTS for p in inner) and (
                called or last in CONSTANTS or bool(_EXCEPTION.fullmatch(last)))
        return False

    changed = True
    while changed:  # a function is plain only if what it reads is
        changed = False
        for name in list(plain):
            if not all(allowed(*chain) for read in reads[name] for chain in read.chains):
                plain.discard(name)
                changed = True
    return frozenset(plain)


def _outside_functions(tree: ast.Module):
    """The nodes of ``tree`` that run when the cell does: not the bodies of its functions and
    lambdas (their defaults, decorators and annotations included)."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):  # and its annotations (x: (LOG := []))
            args = node.args
            stack.extend(node.decorator_list + args.defaults + [d for d in args.kw_defaults if d]
                         + [a.annotation for a in args.posonlyargs + args.args + args.kwonlyargs + [args.vararg, args.kwarg]
                            if a is not None and a.annotation is not None] + ([node.returns] if node.returns else []))
        elif isinstance(node, ast.Lambda):
            stack.extend(node.args.defaults + [d for d in node.args.kw_defaults if d])
        else:
            stack.extend(ast.iter_child_nodes(node))


def library_names(imports: dict[str, str]) -> frozenset[str]:
    """Of ``imports`` (name -> what it imports), the names bound to a library (``np``, ``la`` for
    ``numpy.linalg``) or to one of its functions or constants (``norm``, ``pi``)."""
    return _library_modules(imports) | set(_library_members(imports))


def _is_library(module: str) -> bool:
    """A module of a library, as an import names it (an import can only name modules on the way)."""
    root, *rest = module.split(".")
    return root in LIBRARIES and not any(part in STATEFUL or part.startswith("_") for part in rest)


def _library_modules(imports: dict[str, str]) -> frozenset[str]:
    """Names bound by ``import <library module> [as name]``."""
    return frozenset(name for name, what in imports.items() if ":" not in what and _is_library(what))


def _library_members(imports: dict[str, str]) -> dict[str, str]:
    """Names bound by ``from <library module> import <member>`` (``"numpy.linalg:norm"``), with
    the member's name: it may be anything, so it may only be called, or be a known constant."""
    members = {}
    for name, what in imports.items():
        module, _, member = what.partition(":")
        if member and _is_library(module) and not member.startswith("_") and member not in STATEFUL:
            members[name] = member
    return members


def _reads(function: ast.FunctionDef | ast.AsyncFunctionDef, scope: symtable.SymbolTable | None) -> Reads | None:
    """What ``function``'s body reads as globals when called; ``None`` when it breaks a rule.
    A name that is global in any of its scopes (a comprehension's, a function's inside it) counts
    as global wherever it is read."""
    args = function.args
    defaults = args.defaults + [d for d in args.kw_defaults if d]
    if scope is None or function.decorator_list or not all(_constant(d) or isinstance(d, ast.Name) for d in defaults):
        return None
    # tol=SINGULAR_TOL: the default is read once, and must be a constant (or a plain function)
    chains = {(d.id, (), False) for d in defaults if isinstance(d, ast.Name)}
    global_names, stack = set(), [scope]
    while stack:
        t = stack.pop()
        stack.extend(t.get_children())
        global_names |= {sym.get_name() for sym in t.get_symbols() if sym.is_global() or sym.is_declared_global()}
    # its own annotations are read once, where it is defined; its locals' are never read
    skipped = {id(n) for statement in function.body for a in ast.walk(statement)
               if isinstance(a, ast.AnnAssign) for n in ast.walk(a.annotation)}
    nodes = [n for statement in function.body for n in ast.walk(statement) if id(n) not in skipped]
    parents = {id(child): parent for parent in nodes for child in ast.iter_child_nodes(parent)}
    for node in nodes:
        if isinstance(node, (ast.Global, ast.Nonlocal, ast.ClassDef)):
            return None
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) and (
                getattr(node, "decorator_list", None)
                or not all(_constant(d) for d in node.args.defaults + [d for d in node.args.kw_defaults if d])):
            return None
        if isinstance(node, ast.Import) and not all(a.name in LOCAL_IMPORTS for a in node.names):
            return None  # a module imported inside is a local name no rule would follow
        if isinstance(node, ast.ImportFrom) and (node.level or node.module not in LOCAL_IMPORTS or any(
                a.name in STATEFUL or a.name.startswith("_") for a in node.names)):
            return None
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "type" \
                and len(node.args) + len(node.keywords) != 1:
            return None  # type(name, bases, namespace) makes a class
        if isinstance(node, ast.Attribute):
            if isinstance(node.ctx, (ast.Store, ast.Del)) or (node.attr in STATEFUL and not _sympy_singleton(node, parents)):
                return None
            if node.attr.startswith("_") and node.attr not in _DUNDERS:
                return None  # a private part of anything (sp.Symbol('x').as_dummy()._count)
    for node in nodes:
        if not (isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id in global_names):
            continue
        parts, top = [], node
        while isinstance(parents.get(id(top)), ast.Attribute):
            top = parents[id(top)]
            parts.append(top.attr)
        if any(part.startswith("_") and part not in _DUNDERS for part in parts):
            return None
        above = parents.get(id(top))
        called = isinstance(above, ast.Call) and above.func is top
        if parts and not called and parts[-1][:1].isupper() and parts[-1] not in NUMBERS \
                and not _handed_straight_on(top, parents):
            return None  # B = sp.Basic: a library's class, kept where its attributes can be reached
        chains.add((node.id, tuple(parts), called))
    return Reads(frozenset(chains))


def _handed_straight_on(node: ast.AST, parents: dict) -> bool:
    """Whether ``node`` (a library's class or function, read) goes straight into a call, an index,
    a comparison or an ``except``: ``isinstance(x, np.ndarray)``, ``dtype=np.float64``,
    ``key=np.linalg.norm``, ``np.r_[a, b]``, ``except sp.PolynomialError``."""
    above = parents.get(id(node))
    while isinstance(above, ast.Tuple):
        node, above = above, parents.get(id(above))
    return (isinstance(above, ast.Call) and above.func is not node) or isinstance(above, (ast.keyword, ast.Compare, ast.ExceptHandler)) \
        or (isinstance(above, ast.Subscript) and above.value is node)


def _type_expression(node: ast.AST) -> bool:
    """An annotation that only names types (``float``, ``np.ndarray``, ``list[int] | None``): no
    call, so evaluating it where the function is defined runs nothing."""
    return all(isinstance(n, (ast.Name, ast.Attribute, ast.Subscript, ast.Constant, ast.Tuple, ast.List, ast.BinOp,
                              ast.BitOr, ast.expr_context)) for n in ast.walk(node))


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
