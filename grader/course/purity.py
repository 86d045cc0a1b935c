"""Which of a notebook's functions plainly keep nothing between calls.

A graded run may leave out a handed-out check or try cell that calls the student's code only if
the calls it makes change nothing the graded calls could meet. That is decided here on an
allowlist, never on a list of what is forbidden: a function is *plain* when everything it can
reach is known to keep nothing, and anything else makes every cell run.

A plain function

* reads no global name but the built-ins that keep nothing (:data:`BUILTINS`), constants the
  notebook binds to a literal (a number, a string, a tuple of them: immutable objects), other
  plain functions, and what :data:`TABLE` lists, by fully qualified name (``np.linalg.norm`` is
  ``numpy.linalg.norm`` however it was imported): library functions and classes that return a
  new or an immutable object and keep no state, and immutable constants; a module is only
  reached through, never held;
* reads on any other value only the attributes in :data:`VALUE_ATTRIBUTES` (the methods and
  properties of arrays, SymPy's expressions and matrices, lists, tuples and dicts), so that
  the only objects it can hold are its arguments, what it made, and immutable ones;
* declares nothing ``global`` or ``nonlocal``, sets no attribute, has no decorator and only
  literals (or constants, or plain functions) as defaults, imports only what the table lists,
  defines no class, is no generator, and compares with ``is`` only to ``None``, ``True`` or
  ``False`` (an object's identity would tell a cache's state);
* keeps no object hashed by where it lies in memory (see :func:`_identities_kept_from_sets`),
  and never loops over a set it makes (:func:`_sets_never_iterated`): a set's order follows its
  items' hashes, and a NaN's is where it lies in memory, which what ran before moves;
* lets no text of its own reach code that could run it: almost every SymPy function turns a
  string into code, so a string literal (or ``str(...)``, an f-string, a constant bound to text,
  a default that is text) may flow only where text is inert (a comparison, ``len``, ``print``,
  ``raise``, text joined to text, ``np.einsum``'s subscripts, ``sp.symbols``' names, an option
  such as ``order="F"``), never into another SymPy or NumPy call, an operator with another
  object (``sp.Matrix(...) ** text`` runs it), a method call, a callable it does not know, an
  argument's items, or back out of a function the course's cells call (see :class:`_Text`).

Such a function can change only its arguments and its own locals, and what it may write in a
library (SymPy's caches) it cannot read back. Every cell runs when any of the student's code
sets an attribute (``np.linalg.norm = mine`` would make a library function theirs).

Examples
--------
>>> import ast, symtable
>>> source = "def f(w):\\n    return np.cross(w, [0, 0, 1])\\nCALLS = []\\ndef g(w):\\n    CALLS.append(1)\\n    return f(w)"
>>> cell = read_cell(ast.parse(source), symtable.symtable(source, "<cell>", "exec"))
>>> sorted(plain_functions([cell], {"np": "numpy"}))
['f']
>>> source = "def h(w):\\n    return sp.simplify('1 + 1') * w"
>>> cell = read_cell(ast.parse(source), symtable.symtable(source, "<cell>", "exec"))
>>> sorted(plain_functions([cell], {"sp": "sympy"}))
[]
"""

from __future__ import annotations

import ast
import re
import symtable
from dataclasses import dataclass, field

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
#: Of the built-ins, those that make text of anything, and those whose result is never text.
_TEXT_BUILTINS = frozenset({"str", "repr"})
_CLEAN_BUILTINS = frozenset({"abs", "all", "any", "bool", "callable", "complex", "float", "int", "isinstance",
                             "issubclass", "len", "range", "round", "type", "print", "divmod", "pow"})
#: Of the built-ins, those that call a function they are handed on the items of another argument.
_CALLING_BUILTINS = frozenset({"map", "filter"})
_KEYED_BUILTINS = frozenset({"sorted", "min", "max"})
#: Of the built-ins, those that may be handed text: they neither run it nor apply an operator to it
#: and another object (``sum``, ``pow`` and ``round`` do: ``sum([q], "1 + 1")`` adds text to a
#: quaternion, which SymPy runs), and the exceptions.
_TEXT_SAFE_BUILTINS = frozenset({"print", "len", "isinstance", "issubclass", "bool", "str", "repr", "tuple", "list",
                                 "set", "frozenset", "dict", "zip", "enumerate", "iter", "next", "reversed", "int",
                                 "float", "complex", "abs", "callable", "type", "any", "all", "range", "slice"})

#: What a plain function may reach in a library, by fully qualified name, and what it is: a module
#: (reached through, never read as a value), a function or a class (called, or handed on), or a
#: constant (an immutable object: a number, a singleton of SymPy's, NumPy's ``newaxis``). Each
#: keeps nothing between calls: it returns a new object or an immutable one, and reads no state
#: a call could have changed. Anything not listed (a random generator, error state, print
#: options, a file, a configuration, a registry, a list kept in a module) is out of reach.
_NUMPY_FUNCTIONS = """
abs absolute add all allclose amax amin any append arange arccos arccosh arcsin arcsinh arctan arctan2
arctanh argmax argmin argsort around array array_equal asarray asanyarray ascontiguousarray atleast_1d
atleast_2d atleast_3d block broadcast_arrays broadcast_to cbrt ceil clip column_stack concatenate conj
conjugate copy copysign cos cosh count_nonzero cross cumprod cumsum deg2rad degrees delete diag diagflat
diagonal diff divide dot dstack einsum equal exp expand_dims expm1 eye fabs flatnonzero
flip fliplr flipud floor floor_divide fmax fmin fmod full full_like greater greater_equal hstack hypot
identity imag inner insert isclose iscomplexobj isfinite isinf isnan isreal isrealobj isscalar kron
less less_equal linspace log log10 log1p log2 logical_and logical_not logical_or logical_xor matmul max
maximum mean median meshgrid min minimum mod moveaxis multiply nan_to_num ndim negative nonzero
not_equal ones ones_like outer positive power prod ptp rad2deg radians ravel real reciprocal remainder
repeat reshape roll rot90 round shape sign signbit sin sinh size sort split sqrt square squeeze stack std
subtract sum swapaxes take tan tanh tensordot tile trace transpose tril triu true_divide trunc unique
var vdot vstack where zeros zeros_like
"""
_NUMPY_LINALG = """
cholesky cond det eig eigh eigvals eigvalsh inv lstsq matrix_power matrix_rank multi_dot norm pinv qr
slogdet solve svd
"""
#: (``ndarray`` is a type only, never called: ``np.ndarray(shape)``, as ``np.empty``, hands back
#: memory as the last call of that size left it, a counter across calls)
_NUMPY_TYPES = "ndarray"
_NUMPY_CLASSES = """
float64 float32 float16 int64 int32 int16 int8 uint8 intp complex128 complex64 bool_ integer
floating number generic complexfloating signedinteger
"""
#: (``r_`` and ``c_`` given text look its names up in the caller's frame and globals: text may not
#: reach a library object's subscript, ``_Text._pass``)
_NUMPY_CONSTANTS = "pi e inf nan newaxis euler_gamma True_ False_ r_ c_"
#: (not ``errstate``: an error state object made and not entered is a heap object whose text
#: names its address, which what ran before decides)
_SYMPY_FUNCTIONS = """
Abs acos acot asin atan atan2 cancel symbols collect cos cosh cot count_ops diag diff eye
expand expand_trig factor factor_list fu exp im log ones nsimplify Piecewise Max Min prod re sec sign
simplify sin sinh solve sqrt sympify S tan tanh together trigsimp zeros conjugate
"""
_SYMPY_CLASSES = """
Add Basic Eq Expr Float ImmutableMatrix Integer Matrix MatrixBase Mul Number Poly Pow Quaternion Rational Symbol
"""
_SYMPY_CLASS_METHODS = ("Matrix.hstack Matrix.vstack Matrix.zeros Matrix.eye Matrix.diag Mul.make_args "
                        "Add.make_args simplify.fu.TR10i")
_SYMPY_CONSTANTS = ("pi E I oo zoo nan S.Zero S.One S.Half S.NegativeOne S.Infinity S.NaN S.ImaginaryUnit "
                    "S.Pi S.true S.false true false")
_MATH = """
acos acosh asin asinh atan atan2 atanh ceil comb copysign cos cosh degrees dist erf exp expm1 fabs
factorial floor fmod fsum gcd hypot isclose isfinite isinf isnan log log10 log1p log2 modf perm pow
prod radians remainder sin sinh sqrt tan tanh trunc
"""
_CMATH = "acos asin atan cos exp isclose isfinite isnan log phase polar rect sin sqrt tan"
_ITERTOOLS = "accumulate chain combinations combinations_with_replacement islice pairwise permutations product repeat starmap zip_longest"


def _entries(prefix: str, names: str, kind: str) -> dict[str, str]:
    return {f"{prefix}.{name}": kind for name in names.split()}


TABLE: dict[str, str] = {
    **{m: "module" for m in ("numpy", "numpy.linalg", "sympy", "sympy.simplify.fu", "math", "cmath", "itertools", "functools")},
    **_entries("numpy", _NUMPY_FUNCTIONS, "function"), **_entries("numpy.linalg", _NUMPY_LINALG, "function"),
    **_entries("numpy", _NUMPY_CLASSES, "class"), **_entries("numpy", _NUMPY_TYPES, "type"),
    **_entries("numpy", _NUMPY_CONSTANTS, "constant"),
    **_entries("sympy", _SYMPY_FUNCTIONS, "function"), **_entries("sympy", _SYMPY_CLASSES, "class"),
    **_entries("sympy", _SYMPY_CLASS_METHODS, "function"), **_entries("sympy", _SYMPY_CONSTANTS, "constant"),
    **_entries("math", _MATH, "function"), **_entries("math", "pi e tau inf nan", "constant"),
    **_entries("cmath", _CMATH, "function"), **_entries("cmath", "pi e tau inf nan infj nanj", "constant"),
    **_entries("itertools", _ITERTOOLS, "function"), "functools.reduce": "function",
    # SymPy's order of expressions: it holds the number of a dummy symbol, which counts every
    # dummy the process has made, so it may only decide an order (``key=``), never be a value
    "sympy.default_sort_key": "key",
}

#: Of :data:`TABLE`, the callables that call a function they are handed, or apply an operator to
#: what they are handed (``math.prod``): text may not reach them.
_CALLING = frozenset({"functools.reduce", "itertools.starmap", "itertools.accumulate", "math.prod"})
#: The positions where text is a name or a specification (``np.einsum``'s subscripts), never code nor a part of the result.
_TEXT_POSITIONS = {"sympy.symbols": 0, "sympy.Symbol": 0, "numpy.einsum": 0}
#: Keywords whose text is an option from a fixed set (``order="F"``, ``method="berkowitz"``), never code.
TEXT_KEYWORDS = frozenset({"order", "method", "mode"})
#: Of ``TEXT_KEYWORDS`` and NumPy's, the options NumPy reads that make no text of the result.
_NUMPY_OPTIONS = TEXT_KEYWORDS | {"dtype", "kind", "casting", "indexing", "UPLO", "side", "ord"}

#: The attributes a plain function may read on a value that is not a library's (an argument, a
#: local): the methods and properties of NumPy's arrays, SymPy's expressions and matrices and
#: Python's lists, tuples, dicts and strings that return a new object, an immutable one, or
#: change only the object they are called on. (A class or a module is never such a value: a
#: plain function may only hand a library's class straight on.)
VALUE_ATTRIBUTES = frozenset("""
T H base real imag shape ndim size dtype rows cols args free_symbols is_zero is_number is_positive is_negative
is_nonnegative is_nonpositive is_real is_finite is_square is_symmetric is_Mul is_Add is_Pow is_Symbol
is_Number is_Integer is_Rational is_Matrix is_commutative exp
all any argmax argmin astype clip conj conjugate copy cross cumsum det diagonal diff dot flatten item
max mean min nonzero norm prod ravel reshape round squeeze std sum swapaxes tolist trace transpose
adjugate as_base_exp as_coeff_Mul as_expr as_independent as_numer_denom as_ordered_factors
as_ordered_terms as_real_imag atoms cancel charpoly col col_del cofactor could_extract_minus_sign
doit eigenvals eigenvects evalf expand factor factor_list has inv inverse jacobian LUdecomposition
LUsolve minor minor_submatrix n nullspace pinv rank row row_del simplify solve subs together trigsimp
xreplace applyfunc
append extend insert pop index count keys values items get update setdefault fromkeys sort
a b c d
""".split())
#: Methods of Python's strings that take text as text: called with text, whatever they are called on.
TEXT_METHODS = frozenset({"startswith", "endswith", "upper", "lower", "strip", "split", "join", "isdigit", "isalpha"})
#: Value methods that call a function they are handed.
_CALLING_METHODS = frozenset({"applyfunc"})

_EXCEPTION = re.compile(r"[A-Z]\w*(Error|Exception|Warning)")
#: The attributes with two underscores a plain function may read (text: the name of a function or a type).
_DUNDERS = frozenset({"__name__", "__qualname__"})
#: What a module the student's code imports at its top level may be: one of :data:`TABLE`'s.
MODULES = frozenset(name for name, kind in TABLE.items() if kind == "module")
#: The last part of the name of each of :data:`TABLE`'s constants (``Zero`` of ``sympy.S.Zero``).
_CONSTANT_NAMES = frozenset(name.rsplit(".", 1)[1] for name, kind in TABLE.items() if kind == "constant")


@dataclass(frozen=True)
class Reads:
    """The global names a function's body reads when it is called, each as ``(name, attributes,
    called)``: ``("np", ("linalg", "norm"), True)`` for ``np.linalg.norm(x)``, ``("np", ("pi",),
    False)`` for ``np.pi``, ``("f", (), True)`` for ``f(x)``, ``("TOL", (), False)`` for ``TOL``;
    and the function itself, with the names that are global in it, for the reading of its text."""

    chains: frozenset[tuple[str, tuple[str, ...], bool] | tuple[str, tuple[str, ...], bool, bool]]
    function: ast.FunctionDef | ast.AsyncFunctionDef | None = field(default=None, compare=False)
    global_names: frozenset[str] = frozenset()
    #: the names it imports for itself (``import math`` inside it), as an import at the top would bind them
    imports: tuple[tuple[str, str], ...] = ()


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
    #: module or member :data:`TABLE` lists, a constant or a docstring (no test call, no print, no loop)
    only_definitions: bool = False
    #: of ``constants``, those that hold text (``KIND = "cartesian"``)
    text_constants: frozenset[str] = frozenset()


def read_cell(tree: ast.Module, table: symtable.SymbolTable, nodes: list[ast.AST] | None = None) -> CellDefinitions:
    """What the top-level ``def`` statements of ``tree`` read; see :class:`CellDefinitions`.
    ``table``: the symbol table of the same source, which says which of a function's names are
    its own and which are the notebook's; ``nodes``: every node of ``tree``, when already walked."""
    nodes = list(ast.walk(tree)) if nodes is None else nodes
    scopes = {(t.get_name(), t.get_lineno()): t for t in table.get_children() if t.get_type() == "function"}
    functions = tuple((node.name, _reads(node, scopes.get((node.name, node.lineno)))) for node in tree.body
                      if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)))
    defined = [name for name, _ in functions]
    constants, texts, targets = set(), set(), set()
    for node in tree.body:
        target = node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1 else getattr(node, "target", None)
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and isinstance(target, ast.Name) \
                and node.value is not None and _constant(node.value):
            constants.add(target.id)
            targets.add(id(target))
            if _holds_text(node.value):
                texts.add(target.id)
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
                           all(_a_definition(node, targets) for node in tree.body), frozenset(texts))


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
    if isinstance(node, ast.Import):  # importing a module runs it: only the modules the table lists
        return all(a.name in MODULES for a in node.names)
    if isinstance(node, ast.ImportFrom):
        if node.module == "__future__" and not node.level:
            return True
        return not node.level and node.module in MODULES and all(f"{node.module}.{a.name}" in TABLE for a in node.names)
    return False


def plain_functions(cells: list[CellDefinitions], imports: dict[str, str],
                    exposed: frozenset[str] | None = None) -> frozenset[str]:
    """The names, across ``cells`` (every code cell of a notebook that may run), bound only to
    plain functions. ``imports``: the names bound by nothing but imports, all of the same thing
    (``{"np": "numpy", "norm": "numpy.linalg:norm"}``); those that name what :data:`TABLE` lists
    may be used. ``exposed``: the names the course's own cells may call (what they return is
    theirs to use: it may not be the student's text); ``None``: every function."""
    if any(cell.sets_attributes for cell in cells):
        return frozenset()
    rebound = set().union(*(cell.other_binds for cell in cells))
    qualified = _qualified(imports)
    reads: dict[str, list[Reads | None]] = {}
    for cell in cells:
        for name, read in cell.functions:
            reads.setdefault(name, []).append(read)
    plain = {name for name, found in reads.items() if name not in rebound and None not in found}
    constant = {name for cell in cells for name in cell.constants} - rebound - set(reads)
    texts = {name for cell in cells for name in cell.text_constants} & constant

    def allowed(root: str, parts: tuple[str, ...], called: bool, *rest) -> bool:
        *key, own = rest
        as_key = bool(key and key[0])
        if root in own:  # imported inside the function
            return allowed_in_library(own[root], parts, called, as_key)
        if root in plain:  # a plain function, called, or its name read; handed on only where it is called at once
            return (not parts and (called or as_key)) or parts in (("__name__",), ("__qualname__",))
        if root in constant:  # a number, a string or a tuple of them: nothing to change
            return all(p in VALUE_ATTRIBUTES or p in TEXT_METHODS for p in parts)
        if root in BUILTINS:  # float, dict.fromkeys(...), int.__name__
            return not parts or (len(parts) == 1 and (parts[0] in _DUNDERS or (called and parts[0] == "fromkeys")))
        if root in qualified:  # np.linalg.norm(x), np.pi, sp.S.Zero, norm(x); never np itself, nor np.typecodes
            return allowed_in_library(qualified[root], parts, called, as_key)
        return False

    def allowed_in_library(base: str, parts: tuple[str, ...], called: bool, as_key: bool) -> bool:
        kind = TABLE.get(".".join((base, *parts)))
        if kind == "key":  # what it returns decides an order and nothing else
            return as_key
        if kind is None:  # except sp.polys.polyerrors.PolynomialError: a library's exception, read
            return not called and bool(parts) and bool(_EXCEPTION.fullmatch(parts[-1])) \
                and base.split(".")[0] in ("numpy", "sympy")
        return kind in (("function", "class") if called else ("function", "class", "constant", "type"))

    changed = True
    while changed:  # a function is plain only if what it reads is, and its text goes nowhere it could run
        changed = False
        for name in list(plain):
            if not all(allowed(*chain, _qualified(dict(read.imports)) or qualified)
                       for read in reads[name] for chain in read.chains):
                plain.discard(name)
                changed = True
        if not changed:
            failing = _Text.failing({name: reads[name] for name in plain}, qualified, texts,
                                    set(plain) if exposed is None else set(exposed))
            if failing:
                plain -= failing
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
    """Of ``imports`` (name -> what it imports), the names bound to what :data:`TABLE` lists: a
    module (``np``, ``la`` for ``numpy.linalg``), a function, a class or a constant (``norm``, ``pi``)."""
    return frozenset(name for name, what in _qualified(imports).items() if what in TABLE)


def _qualified(imports: dict[str, str]) -> dict[str, str]:
    """Each imported name with the fully qualified name of what it is bound to (``"np"`` ->
    ``"numpy"``, ``"norm"`` -> ``"numpy.linalg.norm"``), for the modules :data:`TABLE` lists
    and their members (a member it does not list is kept, and then read by nothing plain)."""
    found = {}
    for name, what in imports.items():
        module, _, member = what.partition(":")
        if module in MODULES and not member.startswith("_"):
            found[name] = f"{module}.{member}" if member else module
    return found


def _holds_text(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Constant) and isinstance(n.value, (str, bytes)) for n in ast.walk(node))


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
    imports = {}
    for node in nodes:  # import math inside it: the name is followed as if imported at the top
        if isinstance(node, ast.Import):
            imports.update((a.asname, a.name) if a.asname else (a.name.split(".")[0], a.name.split(".")[0])
                           for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level or not node.module:
                return None
            imports.update((a.asname or a.name, f"{node.module}:{a.name}") for a in node.names)
    local_imports = _qualified(imports)
    if set(imports) - set(local_imports) or any(
            isinstance(n, ast.Name) and isinstance(n.ctx, (ast.Store, ast.Del)) and n.id in imports for n in nodes) \
            or any(isinstance(n, ast.arg) and n.arg in imports for n in ast.walk(function)) \
            or any(f"{m}" not in TABLE for m in local_imports.values()):
        return None  # a module no table lists, or a name that is also bound otherwise
    global_names |= set(local_imports)
    for node in nodes:
        if isinstance(node, (ast.Global, ast.Nonlocal, ast.ClassDef)):
            return None
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) and (
                getattr(node, "decorator_list", None)
                or not all(_constant(d) for d in node.args.defaults + [d for d in node.args.kw_defaults if d])):
            return None
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "type" \
                and len(node.args) + len(node.keywords) != 1:
            return None  # type(name, bases, namespace) makes a class
        if isinstance(node, ast.Attribute):
            if isinstance(node.ctx, (ast.Store, ast.Del)):
                return None
            if node.attr.startswith("_") and node.attr not in _DUNDERS:
                return None  # a private part of anything (sp.Symbol('x').as_dummy()._count)
        if isinstance(node, ast.Compare) and not all(  # x is None; never an identity, which a cache decides
                not isinstance(op, (ast.Is, ast.IsNot)) or _singleton(left) or _singleton(right)
                for op, left, right in zip(node.ops, [node.left, *node.comparators], node.comparators)):
            return None
    if not _identities_kept_from_sets(function, nodes, parents, global_names) \
            or not _sets_never_iterated(nodes, parents, global_names):
        return None
    in_chains = set()
    for node in nodes:
        if not (isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id in global_names):
            continue
        parts, top = [], node
        while isinstance(parents.get(id(top)), ast.Attribute):
            top = parents[id(top)]
            in_chains.add(id(top))
            parts.append(top.attr)
        if any(part.startswith("_") and part not in _DUNDERS for part in parts):
            return None
        above = parents.get(id(top))
        called = isinstance(above, ast.Call) and above.func is top
        if parts and not called and parts[-1][:1].isupper() and parts[-1] not in _CONSTANT_NAMES \
                and not _handed_straight_on(top, parents) \
                and not (_EXCEPTION.fullmatch(parts[-1]) and isinstance(above, (ast.ExceptHandler, ast.Tuple))):
            return None  # B = sp.Basic: a library's class, kept where its attributes can be reached
        chains.add((node.id, tuple(parts), called, _only_a_sort_key(top, parents) or _called_at_once(top, parents)))
    for node in nodes:  # what it reads on any other value: an argument, a local, what a call returned
        if isinstance(node, ast.Attribute) and id(node) not in in_chains and not (
                node.attr in VALUE_ATTRIBUTES or node.attr in TEXT_METHODS or node.attr in _DUNDERS):
            return None
    return Reads(frozenset(chains), function, frozenset(global_names), tuple(sorted(imports.items())))


#: Built-ins that use up an iterator they are handed, keeping none of it but its items.
_CONSUMING = frozenset({"list", "tuple", "set", "frozenset", "dict", "sorted", "sum", "any", "all", "min", "max", "next",
                        "zip", "map", "filter", "enumerate", "reversed", "iter", "len"})
#: Built-ins that make an iterator (an object hashed by where it lies in memory).
_ITERATORS = frozenset({"iter", "zip", "map", "filter", "enumerate", "reversed"})
#: The attributes a plain function may read on a value without calling them: properties, never a
#: bound method (an object hashed by where its object lies in memory).
_PROPERTIES = frozenset("""
T H base real imag shape ndim size dtype rows cols args free_symbols exp a b c d is_zero is_number is_positive
is_negative is_nonnegative is_nonpositive is_real is_finite is_square is_symmetric is_Mul is_Add is_Pow
is_Symbol is_Number is_Integer is_Rational is_Matrix is_commutative
""".split())


def _called_at_once(node: ast.AST, parents: dict) -> bool:
    """Whether ``node`` (a function, read) is handed to what calls it and keeps it not: the function
    of ``map`` or ``filter``, or a sort's ``key``."""
    above = parents.get(id(node))
    return (isinstance(above, ast.Call) and isinstance(above.func, ast.Name) and above.func.id in ("map", "filter")
            and bool(above.args) and above.args[0] is node) or _only_a_sort_key(node, parents)


def _identities_kept_from_sets(function, nodes: list[ast.AST], parents: dict, global_names: set[str]) -> bool:
    """Whether no object the function makes that is hashed by its place in memory (a function, a
    lambda, an iterator, a generator, an exception, a bound method) can be kept, and so put in a
    set, whose order would then tell where it lies (and so what ran before: a left-out figure
    moves it). Each is used up where it is made: a lambda or a function handed to ``map`` or made
    a sort's ``key``; a function defined inside only called; an iterator (``zip``, ``iter``, a
    generator) looped over, unpacked, or handed to what uses it up (``list``, ``next``, ...), or
    kept in a name that only ``next`` and loops read; an exception only raised, and the one an
    ``except`` catches only read in a ``raise`` or a ``print``; a method only called."""
    if any(isinstance(n, (ast.Yield, ast.YieldFrom)) and _owner(n, parents, function) is function for n in nodes) \
            or any(isinstance(n, (ast.AsyncFunctionDef, ast.Await, ast.AsyncFor, ast.AsyncWith)) for n in nodes) \
            or isinstance(function, ast.AsyncFunctionDef):
        return False  # calling it makes a generator or a coroutine
    nested = {n.name: n for n in nodes if isinstance(n, ast.FunctionDef)}
    generators = {name for name, d in nested.items()
                  if any(isinstance(n, (ast.Yield, ast.YieldFrom)) and _owner(n, parents, function) is d for n in ast.walk(d))}
    caught = {n.name for n in nodes if isinstance(n, ast.ExceptHandler) and n.name}
    iterator_names = set()
    for n in nodes:
        if isinstance(n, ast.withitem) and n.optional_vars is not None:
            return False
        if isinstance(n, ast.Assign) and len(n.targets) == 1 and isinstance(n.targets[0], ast.Name) \
                and _makes_iterator(n.value, global_names, nested, generators):
            iterator_names.add(n.targets[0].id)

    def used_up(node: ast.AST) -> bool:
        above = parents.get(id(node))
        if isinstance(above, (ast.For, ast.comprehension)) and above.iter is node:
            return True
        if isinstance(above, ast.YieldFrom) or isinstance(above, ast.Starred):
            return True
        if isinstance(above, ast.Assign) and above.value is node:
            return isinstance(above.targets[0], (ast.Tuple, ast.List)) or (
                len(above.targets) == 1 and isinstance(above.targets[0], ast.Name) and above.targets[0].id in iterator_names)
        if isinstance(above, ast.Call) and node in above.args:
            func = above.func
            if isinstance(func, ast.Name) and func.id in _CONSUMING and func.id in global_names:
                return True
            if isinstance(func, ast.Attribute) and func.attr in ("fromkeys", "join", "extend", "update"):
                return True
            if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name) and func.value.id in global_names \
                    and func.value.id not in nested and func.value.id in ("itertools",):
                return True
        return False

    for n in nodes:
        above = parents.get(id(n))
        if isinstance(n, ast.Lambda) and not _called_at_once(n, parents):
            return False
        if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load):
            if n.id in nested and not (isinstance(above, ast.Call) and above.func is n):
                return False
            if n.id in caught and not any(isinstance(a, ast.Raise) or (isinstance(a, ast.Call) and isinstance(a.func, ast.Name)
                                                                       and a.func.id == "print") for a in _ancestors(n, parents)):
                return False
            if n.id in iterator_names and not used_up(n):
                return False
        if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id in iterator_names for t in n.targets) \
                and not _makes_iterator(n.value, global_names, nested, generators):
            return False
        if isinstance(n, (ast.GeneratorExp, ast.Call)) and _makes_iterator(n, global_names, nested, generators) \
                and not used_up(n):
            return False
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in global_names \
                and (_EXCEPTION.fullmatch(n.func.id) or n.func.id in ("StopIteration", "Exception")) \
                and not (isinstance(above, ast.Raise) and (above.exc is n or above.cause is n)):
            return False  # an exception made but not raised, then kept
        if isinstance(n, ast.Attribute) and isinstance(n.ctx, ast.Load) and n.attr not in _PROPERTIES | _DUNDERS \
                and not (isinstance(above, ast.Call) and above.func is n) and not isinstance(above, ast.Attribute) \
                and not _library_path(n, global_names):
            return False  # a bound method, kept
    return True


_SET_OPERATORS = (ast.BitAnd, ast.BitOr, ast.BitXor, ast.Sub)


def _sets_never_iterated(nodes: list[ast.AST], parents: dict, global_names: set[str]) -> bool:
    """Whether every set the function makes (``set(q)``, ``{a, b}``, ``S & T``) is only asked
    whether it holds something, how big it is, or is compared: never looped over, turned into a
    sequence, handed on or returned. A set's order is that of its items' hashes, and a NaN's (and
    any object's hashed by identity) is where it lies in memory, which what ran before moves."""
    def makes_set(node: ast.AST) -> bool:
        if isinstance(node, (ast.Set, ast.SetComp)):
            return True
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("set", "frozenset") \
                and node.func.id in global_names:
            return True
        if isinstance(node, ast.BinOp) and isinstance(node.op, _SET_OPERATORS):
            return makes_set(node.left) or makes_set(node.right)
        return isinstance(node, ast.Name) and node.id in names

    names = set()
    for _ in range(3):  # names bound to sets, and to sets made of them
        names |= {t.id for n in nodes if isinstance(n, ast.Assign) and makes_set(n.value) for t in n.targets
                  if isinstance(t, ast.Name)}
        names |= {n.target.id for n in nodes if isinstance(n, ast.AugAssign) and isinstance(n.target, ast.Name)
                  and makes_set(n.value)}

    def a_test(node: ast.AST) -> bool:
        above = parents.get(id(node))
        return (isinstance(above, (ast.If, ast.While, ast.IfExp, ast.Assert)) and above.test is node) \
            or (isinstance(above, ast.comprehension) and node in above.ifs) \
            or (isinstance(above, ast.UnaryOp) and isinstance(above.op, ast.Not)) \
            or (isinstance(above, ast.BoolOp) and a_test(above))

    for node in nodes:
        if isinstance(node, ast.Name) and node.id in ("set", "frozenset") and node.id in global_names \
                and not (isinstance(parents.get(id(node)), ast.Call) and parents[id(node)].func is node):
            return False  # map(set, xs): sets no reading follows
        if not makes_set(node):
            continue
        above = parents.get(id(node))
        if isinstance(above, ast.BinOp) and isinstance(above.op, _SET_OPERATORS) or isinstance(above, ast.Compare) \
                or a_test(node) or (isinstance(above, ast.Call) and isinstance(above.func, ast.Name)
                                    and above.func.id in ("len", "bool") and above.func.id in global_names) \
                or (isinstance(above, ast.Assign) and above.value is node
                    and all(isinstance(t, ast.Name) and t.id in names for t in above.targets)) \
                or (isinstance(above, ast.AugAssign) and above.value is node and isinstance(above.target, ast.Name)
                    and above.target.id in names) \
                or (isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)) \
                or (isinstance(above, ast.AugAssign) and above.target is node):
            continue
        return False
    return True


def _library_path(node: ast.Attribute, global_names: set[str]) -> bool:
    """``np.linalg.norm``, ``sp.S.Zero``: a path from a global name (what it reaches is the table's to say)."""
    root = node
    while isinstance(root, ast.Attribute):
        root = root.value
    return isinstance(root, ast.Name) and root.id in global_names


def _makes_iterator(node: ast.AST, global_names: set[str], nested: dict, generators: set[str]) -> bool:
    if isinstance(node, ast.GeneratorExp):
        return True
    if not isinstance(node, ast.Call):
        return False
    func = node.func
    if isinstance(func, ast.Name):
        return (func.id in _ITERATORS and func.id in global_names) or func.id in generators
    return isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name) and func.value.id == "itertools" \
        and func.value.id in global_names


def _owner(node: ast.AST, parents: dict, top: ast.AST) -> ast.AST:
    """The function (or lambda) whose body ``node`` is in."""
    for above in _ancestors(node, parents):
        if isinstance(above, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            return above
    return top


def _ancestors(node: ast.AST, parents: dict):
    while id(node) in parents:
        node = parents[id(node)]
        yield node


def _only_a_sort_key(node: ast.AST, parents: dict) -> bool:
    """Whether what ``node`` (read, perhaps called) gives decides only an order: it is the ``key``
    of ``sorted``, ``min``, ``max`` or a ``sort`` (``sorted(xs, key=sp.default_sort_key)``), or
    is called as the body of a lambda that is one, or as an item of the tuple that body is
    (``key=lambda c: (sp.count_ops(c), sp.default_sort_key(c))``)."""
    above = parents.get(id(node))
    if isinstance(above, ast.Call) and above.func is node:  # called: in a lambda's body
        body = parents.get(id(above))
        inside = above
        if isinstance(body, ast.Tuple):
            inside, body = body, parents.get(id(body))
        if not (isinstance(body, ast.Lambda) and body.body is inside):
            return False
        node, above = body, parents.get(id(body))
    if not (isinstance(above, ast.keyword) and above.arg == "key"):
        return False
    call = parents.get(id(above))
    return isinstance(call, ast.Call) and (
        (isinstance(call.func, ast.Name) and call.func.id in _KEYED_BUILTINS)
        or (isinstance(call.func, ast.Attribute) and call.func.attr == "sort"))


def _singleton(node: ast.AST) -> bool:
    return isinstance(node, ast.Constant) and (node.value is None or node.value is True or node.value is False)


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


def _constant(node: ast.AST) -> bool:
    """A value no code can change: a number, a string, ``None``, a tuple of them, arithmetic on them."""
    if isinstance(node, ast.Constant):
        return True
    if isinstance(node, ast.UnaryOp):
        return _constant(node.operand)
    if isinstance(node, ast.BinOp):
        return _constant(node.left) and _constant(node.right)
    return isinstance(node, ast.Tuple) and all(_constant(e) for e in node.elts)


class _Text:
    """Where text can go in one plain function (``function``): every name it binds is read as one
    that may hold the student's text, or not, whatever the order of its statements (so a name
    that holds text anywhere holds it everywhere); the text it starts from is its own string
    literals but docstrings, f-strings, ``str`` and ``repr`` of anything, a type's ``__name__``,
    constants bound to text, parameters whose default is text or that a caller hands text, and
    the names an ``except ... as`` binds. Text from the course (an argument such as
    ``joint_types``) is the course's, the same in every run, and is not followed.

    It is *sunk* (the function is not plain) where it reaches code that could run it: a SymPy
    call (but ``sp.symbols``' names and a literal option such as ``method="berkowitz"``), a
    method call (but a string's own, and literal options), a NumPy call but as an option
    (``dtype="float64"``, ``np.einsum``'s subscripts: NumPy applies operators to the objects of
    an array), an operator with another object (``sp.Matrix(...) ** text``, a quaternion plus
    text: SymPy runs it; text joined to text, or formatting a value, is text), a built-in that
    adds, compares or rounds (``sum``, ``pow``, ``sorted``), a callable the reading does not know
    (a local, what a call returned), a function that calls another on it (``map``,
    ``functools.reduce``, ``applyfunc``), or an item of an argument (``w += [text]`` too); and
    where a function the course's cells call returns it. It may go into a comparison, ``len``,
    ``print``, an f-string, an exception, and a plain function, whose parameter then holds text
    in turn."""

    def __init__(self, function, global_names: frozenset[str], tainted: set[str], context: dict,
                 imports: tuple[tuple[str, str], ...] = ()):
        self.function, self.globals = function, global_names
        self.context = {**context, "qualified": {**context["qualified"], **_qualified(dict(imports))}}
        nodes = list(ast.walk(function))
        self.parents = {id(child): parent for parent in nodes for child in ast.iter_child_nodes(parent)}
        self.owner: dict[int, ast.AST] = {}
        stack = [(function, function)]
        while stack:
            node, owner = stack.pop()
            for child in ast.iter_child_nodes(node):
                self.owner[id(child)] = owner
                stack.append((child, child if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) else owner))
        self.nodes = [n for n in nodes if n is not function]
        defs = [n for n in self.nodes if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
        stored = {n.id for n in self.nodes if isinstance(n, ast.Name) and isinstance(n.ctx, (ast.Store, ast.Del))}
        stored |= {n.arg for n in self.nodes if isinstance(n, ast.arg)} | set(_parameters(function))
        # a def followed as such only where nothing else binds its name (f = sp.simplify after def f)
        self.nested = {n.name: n for n in defs if n.name not in stored and [d.name for d in defs].count(n.name) == 1}
        self.bound = {n.id for n in self.nodes if isinstance(n, ast.Name) and isinstance(n.ctx, (ast.Store, ast.Del))}
        self.bound |= set(self.nested) | {a for f in [function, *self.nested.values()] for a in _parameters(f)}
        self.bound |= {n.arg for n in self.nodes if isinstance(n, ast.arg)}
        self.bound |= {n.name for n in self.nodes if isinstance(n, (ast.ExceptHandler, ast.MatchAs, ast.MatchStar)) and n.name}
        self.bound -= set(dict(imports))  # import math inside: bound, and read as the module
        self.env: dict[str, list[bool]] = {name: [True, True] for name in tainted}
        self.sunk, self.returns, self.calls = False, False, {}
        # the names bound only to strings (message = "..." then message += "..."), which += rebinds
        assigned: dict[str, list[ast.AST]] = {}
        for n in self.nodes:
            if isinstance(n, ast.Assign):
                for target in n.targets:
                    assigned.setdefault(getattr(target, "id", ""), []).append(n.value)
            elif isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store) and not isinstance(
                    self.parents.get(id(n)), (ast.Assign, ast.AugAssign)):
                assigned.setdefault(n.id, []).append(None)
        params = {a for f in [function, *self.nested.values()] for a in _parameters(f)}
        self.strings = {name for name, values in assigned.items() if name and name not in params and all(
            isinstance(v, (ast.JoinedStr, ast.Constant)) and not isinstance(getattr(v, "value", ""), (int, float, complex))
            and getattr(v, "value", "") is not None for v in values)}
        self.has_text = False

    # -- what an expression may hold -------------------------------------------------------------
    def text(self, node: ast.AST | None) -> bool:
        if node is None:
            return False
        if isinstance(node, ast.Constant):  # "" holds no text: "".join(joint_types) is the course's
            return isinstance(node.value, (str, bytes)) and node.value != type(node.value)()
        if isinstance(node, (ast.JoinedStr, ast.FormattedValue)):
            return True
        if isinstance(node, ast.Name):
            return self.env.get(node.id, [False])[0] or (node.id in self.context["texts"] and node.id in self.globals)
        if isinstance(node, ast.Attribute):
            return node.attr in _DUNDERS or self.text(node.value) and not self._library(node)
        if isinstance(node, ast.Subscript):
            if isinstance(node.value, ast.Dict):  # {"cartesian": A, ...}[kind] is one of the values
                return any(self.text(v) for v in node.value.values)
            if isinstance(node.value, ast.Name) and node.value.id in self.env:
                return self.env[node.value.id][1]
            return self.text(node.value)
        if isinstance(node, ast.Call):
            return self._call_text(node)
        if isinstance(node, ast.Compare):
            return False
        if isinstance(node, ast.IfExp):
            return self.text(node.body) or self.text(node.orelse)
        if isinstance(node, ast.Lambda):
            return self.text(node.body)
        if isinstance(node, (ast.ListComp, ast.SetComp, ast.GeneratorExp)):
            return self.text(node.elt)
        if isinstance(node, ast.DictComp):
            return self.text(node.key) or self.text(node.value)
        if isinstance(node, ast.NamedExpr):
            return self.text(node.value)
        return any(self.text(child) for child in ast.iter_child_nodes(node) if isinstance(child, ast.expr))

    def _library(self, node: ast.AST) -> bool:
        root = node
        while isinstance(root, ast.Attribute):
            root = root.value
        return isinstance(root, ast.Name) and root.id in self.globals and root.id not in self.bound \
            and root.id in self.context["qualified"]

    def _callee(self, func: ast.AST) -> tuple[str, str]:
        """What is called: ``("builtin", "len")``, ``("library", "numpy.linalg.norm")``, ``("plain",
        "skew")``, ``("nested", "rot_z")``, ``("method", "subs")``, or ``("unknown", "")``."""
        if isinstance(func, ast.Name):
            name = func.id
            if name in self.bound:
                return ("nested", name) if name in self.nested else ("unknown", "")
            if name in self.context["plain"]:
                return "plain", name
            if name in BUILTINS:
                return "builtin", name
            if name in self.context["qualified"]:
                return "library", self.context["qualified"][name]
            return "unknown", ""
        if isinstance(func, ast.Attribute):
            parts, root = [], func
            while isinstance(root, ast.Attribute):
                parts.append(root.attr)
                root = root.value
            if isinstance(root, ast.Name) and root.id in self.globals and root.id not in self.bound:
                if root.id in self.context["qualified"]:
                    return "library", ".".join((self.context["qualified"][root.id], *reversed(parts)))
                if root.id in BUILTINS:
                    return "builtin", f"{root.id}.{func.attr}"
                if root.id in self.context["texts"]:
                    return "method", func.attr
                return "unknown", ""
            return "method", func.attr
        return "unknown", ""

    def _options(self, call: ast.Call, callee: str, numpy: bool) -> tuple[list[ast.AST], list[ast.AST]]:
        """The arguments of ``call`` that are options (never code, no part of what it returns), and the others."""
        options, others = [], []
        # sp.symbols('a b'): names, as long as nothing else can turn them into something else
        # (cls=sp.simplify would run each name as code; real=True is all a name may come with)
        named = _TEXT_POSITIONS.get(callee) is not None and not any(isinstance(a, ast.Starred) for a in call.args) and all(
            k.arg is not None and isinstance(k.value, ast.Constant) and isinstance(k.value.value, bool) for k in call.keywords)
        for k, arg in enumerate(call.args):
            (options if (named or callee.startswith("numpy.")) and _TEXT_POSITIONS.get(callee) == k else others).append(arg)
        for keyword in call.keywords:  # a literal that is a bare name: were it ever run, it would name, not do
            literal = isinstance(keyword.value, ast.Constant) and isinstance(keyword.value.value, str) \
                and keyword.value.value.isidentifier()
            option = keyword.arg in _NUMPY_OPTIONS if numpy else (keyword.arg in TEXT_KEYWORDS and literal)
            (options if option else others).append(keyword.value)
        return options, others

    def _call_text(self, call: ast.Call) -> bool:
        kind, name = self._callee(call.func)
        arguments = [*call.args, *(k.value for k in call.keywords)]
        if kind == "builtin":
            if name in _TEXT_BUILTINS:
                return True
            return name not in _CLEAN_BUILTINS and any(map(self.text, arguments))
        if kind == "library":
            _, others = self._options(call, name, name.split(".")[0] in ("numpy", "math", "cmath"))
            return any(map(self.text, others))
        if kind == "plain":
            return self.context["returns"].get(name, False)
        if kind == "nested":
            return self.env.get(name, [False])[0]
        if kind == "method":  # x.ravel(order="F"): an option is no part of what it returns
            _, others = self._options(call, "", False)
            receiver = call.func.value
            if name in ("get", "values", "pop") and isinstance(receiver, (ast.Dict, ast.Name)):
                # {"euler_zyz": np.sin, ...}.get(kind) is one of the values (or the default given)
                values = any(map(self.text, receiver.values)) if isinstance(receiver, ast.Dict) \
                    else self.env.get(receiver.id, [False, self.text(receiver)])[1]
                return values or any(map(self.text, call.args[1:])) or any(self.text(k.value) for k in call.keywords)
            return self.text(receiver) or any(map(self.text, others))
        return self.text(call.func) or any(map(self.text, arguments))

    # -- where it goes ---------------------------------------------------------------------------
    def bind(self, target: ast.AST, text: bool, items: bool | None = None) -> None:
        items = text if items is None else items
        if isinstance(target, ast.Name):
            held = self.env.setdefault(target.id, [False, False])
            held[0] |= text
            held[1] |= items
        elif isinstance(target, (ast.Tuple, ast.List)):
            for element in target.elts:
                self.bind(element, text)
        elif isinstance(target, ast.Starred):
            self.bind(target.value, text)
        elif text:  # into an item of something: perhaps an argument, which the caller holds
            self.sunk, self.where = True, getattr(self, "where", None) or target

    def _pass(self) -> None:
        for node in self.nodes:
            if isinstance(node, ast.Assign):
                items = any(map(self.text, node.value.values)) if isinstance(node.value, ast.Dict) else None
                for target in node.targets:
                    self.bind(target, self.text(node.value), items)
            elif isinstance(node, ast.AnnAssign) and node.value is not None:
                self.bind(node.target, self.text(node.value))
            elif isinstance(node, ast.AugAssign):  # x += ['text'] changes a list in place: perhaps an argument
                text = self.text(node.value)
                if text and not (isinstance(node.target, ast.Name) and node.target.id in self.strings
                                 and isinstance(node.op, ast.Add) and self._certainly_text(node.value)):
                    self.sunk, self.where = True, getattr(self, "where", None) or node
                self.bind(node.target, text)
            elif isinstance(node, ast.BinOp) and (self.text(node.left) or self.text(node.right)):
                # an operator hands text to the other object (a matrix ** text, a quaternion + text
                # runs it): only text with text, or text formatting something ("%d" % n)
                if not ((isinstance(node.op, ast.Add) and self._certainly_text(node.left) and self._certainly_text(node.right))
                        or (isinstance(node.op, ast.Mod) and self._certainly_text(node.left))):
                    self.sunk, self.where = True, getattr(self, "where", None) or node
            elif isinstance(node, (ast.For, ast.AsyncFor, ast.comprehension)):
                self.bind(node.target, self.text(node.iter))
            elif isinstance(node, ast.withitem) and node.optional_vars is not None:
                self.bind(node.optional_vars, self.text(node.context_expr))
            elif isinstance(node, ast.NamedExpr):
                self.bind(node.target, self.text(node.value))
            elif isinstance(node, (ast.ExceptHandler, ast.MatchAs, ast.MatchStar)) and node.name:
                self.bind(ast.Name(node.name, ast.Store()), True)
            elif isinstance(node, (ast.Return, ast.Yield, ast.YieldFrom)) and self.text(node.value):
                owner = self.owner.get(id(node))
                if owner is self.function:
                    self.returns = True
                elif isinstance(owner, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    self.bind(ast.Name(owner.name, ast.Store()), True)
            elif isinstance(node, ast.Lambda):
                fed = self._fed(node)  # what it is called on: the items sorted or mapped, else anything
                if self.has_text if fed is None else any(map(self.text, fed)):
                    for name in _parameters(node):
                        self.bind(ast.Name(name, ast.Store()), True)
                for name in _text_defaults(node, self.context["texts"]):
                    self.bind(ast.Name(name, ast.Store()), True)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for name in _text_defaults(node, self.context["texts"]):
                    self.bind(ast.Name(name, ast.Store()), True)
                if self.has_text and any(isinstance(n, ast.Name) and n.id == node.name and not (
                        isinstance(self.parents.get(id(n)), ast.Call) and self.parents[id(n)].func is n)
                        for n in self.nodes):  # handed on as a value: called where the reading cannot follow
                    for name in _parameters(node):
                        self.bind(ast.Name(name, ast.Store()), True)
            elif isinstance(node, ast.Subscript) and self._library(node.value) and self.text(node.slice):
                # np.r_["omega"] reads the name omega from the caller's frame: a library's item by text runs it
                self.sunk, self.where = True, getattr(self, "where", None) or node
            elif isinstance(node, ast.Call):
                self._check(node)

    def _certainly_text(self, node: ast.AST) -> bool:
        """Whether ``node`` is a string, whatever runs: a literal, an f-string, ``str(...)``, text joined."""
        if isinstance(node, ast.Constant):
            return isinstance(node.value, str)
        if isinstance(node, ast.JoinedStr):
            return True
        if isinstance(node, ast.Name):
            return node.id in self.strings
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _TEXT_BUILTINS \
                and node.func.id not in self.bound:
            return True
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Mod)):
            return self._certainly_text(node.left) and (isinstance(node.op, ast.Mod) or self._certainly_text(node.right))
        return False

    def _fed(self, node: ast.Lambda) -> list[ast.AST] | None:
        """What a lambda is called on where that can be read: the iterable of ``sorted(xs,
        key=lambda ...)`` (``min``, ``max``, ``xs.sort``), the iterables of ``map(lambda ..., xs)``."""
        above = self.parents.get(id(node))
        if isinstance(above, ast.keyword) and above.arg == "key":
            call = self.parents.get(id(above))
            if isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and call.func.id in _KEYED_BUILTINS \
                    and call.func.id not in self.bound:
                return list(call.args)
            if isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute) and call.func.attr == "sort":
                return [call.func.value]
        if isinstance(above, ast.Call) and isinstance(above.func, ast.Name) and above.func.id in _CALLING_BUILTINS \
                and above.func.id not in self.bound and above.args and above.args[0] is node:
            return list(above.args[1:])
        return None

    def _check(self, call: ast.Call) -> None:
        texts = [a for a in [*call.args, *(k.value for k in call.keywords)] if self.text(a)]
        if not texts:
            return
        sunk, self.sunk = self.sunk, False
        self._check_text(call)
        if self.sunk and not sunk:
            self.where = call  # for a reader: the first call that would run text
        self.sunk |= sunk

    def _check_text(self, call: ast.Call) -> None:
        kind, name = self._callee(call.func)
        if kind == "builtin":
            if name not in _TEXT_SAFE_BUILTINS and not _EXCEPTION.fullmatch(name) and name != "StopIteration":
                self.sunk = True
        elif kind == "library":
            root = name.split(".")[0]
            if name in _CALLING:
                self.sunk = True
            elif root not in ("math", "cmath", "itertools"):
                # SymPy runs text; NumPy applies operators to objects (an array of quaternions plus
                # text): text only as an option (dtype="float64", np.einsum's subscripts, sp.symbols' names)
                _, others = self._options(call, name, root == "numpy")
                self.sunk |= any(map(self.text, others))
        elif kind in ("plain", "nested"):
            functions = self.context["functions"].get(name, []) if kind == "plain" else [self.nested[name]]
            for function in functions:
                reached = _parameters_reached(function, call, self.text)
                if kind == "plain":
                    self.calls.setdefault(name, set()).update(reached)
                else:
                    for parameter in reached:
                        self.bind(ast.Name(parameter, ast.Store()), True)
        elif kind == "method" and name in TEXT_METHODS:
            pass
        elif kind == "method" and name not in _CALLING_METHODS:
            options, others = self._options(call, "", False)
            self.sunk |= any(map(self.text, others))
        else:
            self.sunk = True

    def run(self) -> _Text:
        self.has_text = any(self.text(n) for n in self.nodes if isinstance(n, ast.expr)
                            and not (isinstance(self.parents.get(id(n)), ast.Expr) and isinstance(n, ast.Constant)))
        for _ in range(len(self.nodes) + 2):  # until nothing more holds text
            before = (repr(sorted(self.env.items())), self.returns)
            self._pass()
            if (repr(sorted(self.env.items())), self.returns) == before:
                break
        return self

    @classmethod
    def failing(cls, reads: dict[str, list[Reads]], qualified: dict[str, str], texts: set[str],
                exposed: set[str]) -> set[str]:
        """Of the functions ``reads`` holds (all plain by their reads), those whose text could
        reach code that runs it, read over all of them at once: a parameter a caller hands text
        holds text in the function called, and a function that returns text hands it back."""
        functions = {name: [r.function for r in found] for name, found in reads.items()}
        tainted = {name: {p for f in found for p in _text_defaults(f, texts)} for name, found in functions.items()}
        context = {"plain": set(functions), "functions": functions, "qualified": qualified, "texts": texts,
                   "returns": {name: False for name in functions}}
        read_once: dict[tuple, _Text] = {}  # a function is read again only when what it is handed changed

        def read(name: str, r: Reads) -> _Text:
            key = (id(r.function), frozenset(tainted[name]), frozenset(k for k, v in context["returns"].items() if v))
            if key not in read_once:
                read_once[key] = cls(r.function, r.global_names, tainted[name], context, r.imports).run()
            return read_once[key]

        for _ in range(len(functions) * 4 + 4):
            results = {name: [read(name, r) for r in found] for name, found in reads.items()}
            before = (repr(sorted((k, sorted(v)) for k, v in tainted.items())), repr(sorted(context["returns"].items())))
            for name, found in results.items():
                for result in found:
                    context["returns"][name] |= result.returns
                    for callee, parameters in result.calls.items():
                        tainted[callee] |= parameters
            if (repr(sorted((k, sorted(v)) for k, v in tainted.items())), repr(sorted(context["returns"].items()))) == before:
                break
        return {name for name, found in results.items()
                if any(r.sunk for r in found) or (context["returns"][name] and name in exposed)}


def _parameters(function: ast.AST) -> list[str]:
    args = function.args
    return [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs + [args.vararg, args.kwarg] if a is not None]


def _text_defaults(function: ast.AST, texts: set[str]) -> set[str]:
    """The parameters of ``function`` whose default is text (a literal, or a constant bound to text)."""
    args = function.args
    positional = args.posonlyargs + args.args
    pairs = list(zip(positional[len(positional) - len(args.defaults):], args.defaults))
    pairs += [(a, d) for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None]
    return {a.arg for a, d in pairs if _holds_text(d) or (isinstance(d, ast.Name) and d.id in texts)}


def _parameters_reached(function: ast.AST, call: ast.Call, text) -> set[str]:
    """The parameters of ``function`` that ``call`` hands text (all of them, through ``*`` or ``**``)."""
    args = function.args
    positional = [a.arg for a in args.posonlyargs + args.args]
    names = _parameters(function)
    reached = set()
    for k, arg in enumerate(call.args):
        if not text(arg):
            continue
        if isinstance(arg, ast.Starred):
            return set(names)
        reached.add(positional[k] if k < len(positional) else (args.vararg.arg if args.vararg else ""))
    for keyword in call.keywords:
        if not text(keyword.value):
            continue
        if keyword.arg is None:
            return set(names)
        reached.add(keyword.arg if keyword.arg in names else (args.kwarg.arg if args.kwarg else ""))
    return reached - {""}
