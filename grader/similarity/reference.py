"""The reference's code as ``jgrade similarity`` compares it, read from ``reference/``'s files.

For each graded function, two documents: its source in ``reference/`` and its ``jgrade solve``
answer cell (:func:`grader.course.solve.solution_source`: the function with the imports,
constants and helpers it uses); for a notebook, the reference modules' files and all the solve
notebook's answer cells. ``jgrade solve`` finds what a function uses by importing the reference
(and with it SymPy: half a second, more than the rest of a small class's comparison). Here the
same is found without importing it: each module's code is compiled, not run, so the names a
function uses are those Python itself lists (``co_names``); what each name is bound to is read
from the module's top-level statements. Where that reading cannot be sure what a name is (a value
that is not a literal, a name bound twice or in a branch, a decorated function, a library's name
that is not a plain function of its module), the reference is imported and solved as ``jgrade
solve`` does. ``tests/similarity/test_similarity_speed.py`` checks that both give every
document of the course to the character.

Examples
--------
>>> ref = reference_code("01_rigid_motion")
>>> sorted(o.label for o in ref.functions["skew"])
['jgrade solve', 'reference/rigid_motion.py']
"""

from __future__ import annotations

import ast
import hashlib
import importlib.machinery
import inspect
import json
import sys
import textwrap
import types
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from exercises.names import NOTEBOOKS

from grader.layout import ROOT

#: The file name of the reference's documents taken from the ``jgrade solve`` notebooks.
SOLVE = "jgrade solve"
#: ``grader.course.solve.GIVEN``: the names the notebooks' given cell provides.
GIVEN = frozenset({"fk_all", "dh_transform", "draw_robot", "draw_planar"})
PACKAGE = ROOT / "reference"


@dataclass(frozen=True)
class ReferenceCode:
    """The reference's code for one notebook, as documents: per graded function, its source in
    ``reference/`` and its ``jgrade solve`` answer cell; for the notebook, the reference modules'
    files and all the solve notebook's answer cells."""

    notebook: str
    functions: dict
    whole: dict


def _owner(file: str):
    from grader.similarity.code import Owner

    return Owner("reference", file, is_reference=True)


#: The documents already known in this process (:func:`kept_reference`), by notebook.
_KNOWN: dict[str, ReferenceCode] = {}


@lru_cache(maxsize=None)
def reference_code(notebook: str) -> ReferenceCode:
    """The reference's documents for ``notebook``: read from its files (:func:`read_reference`),
    or, where that reading is not sure, as :func:`imported_reference` finds them."""
    if notebook in _KNOWN:
        return _KNOWN[notebook]
    try:
        return read_reference(notebook)
    except Exception:  # noqa: BLE001 - Unsure, or a file the reading did not expect: jgrade solve's way is right
        return imported_reference(notebook)


# --- the documents kept, so that a rerun reads no file of the reference ------------------------

#: How the documents are kept (:func:`kept_reference`): documents kept another way are not read.
KEPT_AS = "reference-documents-1"


@lru_cache(maxsize=None)
def sources_key(package: Path = PACKAGE) -> str:
    """What the reference's documents are read from, as a digest: every file of ``package`` (its
    path and bytes), this module's own code (how they are read), the course's names and Python's
    version. Any change to any of them gives another key.

    Examples
    --------
    >>> len(sources_key()), sources_key() == sources_key(PACKAGE)
    (64, True)
    """
    h = hashlib.sha256(f"{KEPT_AS}\0{sys.version}\0{sorted(NOTEBOOKS.items())!r}\0{sorted(GIVEN)!r}\0".encode())
    h.update(Path(__file__).read_bytes())
    for path in sorted(Path(package).rglob("*.py")):
        h.update(b"\0" + path.relative_to(package).as_posix().encode("utf-8", "surrogateescape") + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()


def kept_reference(notebook: str, get, put) -> ReferenceCode:
    """:func:`reference_code`, kept: ``get(key)`` gives the text kept under ``key`` (or
    ``None``), ``put(key, text)`` keeps one (a gradebook's, :class:`~grader.similarity.store.SimilarityStore`).

    The key is what the documents are read from (:func:`sources_key`, and the notebook); the
    text also says which library modules the reading looked at and a digest of each one's file.
    What is kept is used only when it is whole and well formed (the notebook's functions, in the
    course's order, each document a file's name and its text) and every one of those library
    files is as it was; else (a change, a text cut short or written by anything else) the
    documents are read again, and kept in its place.
    """
    key = hashlib.sha256(f"{sources_key()}\0{notebook}".encode()).hexdigest()
    try:
        text = get(key)
    except Exception:  # noqa: BLE001 - a store that cannot be read is a store with nothing in it
        text = None
    found = _from_kept(notebook, text) if text is not None else None
    if found is None:
        global _consulted
        _consulted = []
        try:
            found = read_reference(notebook)
            libraries = {m: _library_digest(m) for m in sorted(set(_consulted))}
        except Exception:  # noqa: BLE001 - as reference_code: jgrade solve's way, not kept
            found, libraries = imported_reference(notebook), None
        finally:
            _consulted = None
        if libraries is not None:
            put(key, _to_kept(found, libraries))
    _KNOWN[notebook] = found
    return found


#: The library modules :func:`_library_function` looked at, while :func:`kept_reference` reads.
_consulted: list | None = None


def _to_kept(ref: ReferenceCode, libraries: dict[str, str]) -> str:
    return json.dumps({"libraries": libraries,
                       "functions": [[task, [[o.file, text] for o, text in docs.items()]]
                                     for task, docs in ref.functions.items()],
                       "whole": [[o.file, text] for o, text in ref.whole.items()]}, ensure_ascii=False)


def _from_kept(notebook: str, text) -> ReferenceCode | None:
    """The documents in ``text`` (:func:`_to_kept`), or ``None`` when it is not what
    :func:`_to_kept` writes for ``notebook`` or a library file it names has changed."""
    try:
        kept = json.loads(text) if isinstance(text, str) else None
    except (ValueError, RecursionError):
        return None

    def documents(rows) -> dict | None:
        if not isinstance(rows, list) or not rows or not all(
                isinstance(r, list) and len(r) == 2 and all(isinstance(x, str) for x in r) and r[0] for r in rows):
            return None
        found = {_owner(file): text for file, text in rows}
        return found if len(found) == len(rows) else None

    if not isinstance(kept, dict) or set(kept) != {"libraries", "functions", "whole"}:
        return None
    libraries, functions, whole = kept["libraries"], kept["functions"], kept["whole"]
    if not isinstance(libraries, dict) or not isinstance(functions, list) or not all(
            isinstance(m, str) and isinstance(d, str) for m, d in libraries.items()):
        return None
    if [f[0] if isinstance(f, list) and len(f) == 2 else None for f in functions] != list(NOTEBOOKS[notebook]):
        return None
    read = {task: documents(rows) for task, rows in functions}
    whole_read = documents(whole)
    if whole_read is None or any(d is None for d in read.values()):
        return None
    if any(_library_digest(m) != d for m, d in libraries.items()):
        return None
    return ReferenceCode(notebook, read, whole_read)


@lru_cache(maxsize=None)
def _library_digest(module: str) -> str:
    """The SHA-256 of the file :func:`_library_function` reads for the library ``module`` (its
    file as imported, or as found), or ``""`` when there is none."""
    loaded = sys.modules.get(module)
    origin = getattr(loaded, "__file__", None) if loaded is not None else None
    if origin is None:
        parts = module.split(".")
        try:
            spec = importlib.machinery.PathFinder.find_spec(parts[0])
            for i in range(1, len(parts)):
                if spec is None or not spec.submodule_search_locations:
                    return ""
                spec = importlib.machinery.PathFinder.find_spec(".".join(parts[:i + 1]), spec.submodule_search_locations)
        except (ImportError, ValueError):
            return ""
        origin = spec.origin if spec is not None else None
    try:
        return hashlib.sha256(Path(origin).read_bytes()).hexdigest() if origin else ""
    except OSError:
        return ""


class Unsure(Exception):
    """What a name of the reference is bound to cannot be told without running the module."""


def read_reference(notebook: str, package: Path = PACKAGE) -> ReferenceCode:
    """The reference's documents for ``notebook``, from the files of ``package``, none of them
    run; ``Unsure`` where a name used cannot be told from the files alone."""
    defined = set(GIVEN)
    functions: dict = {}
    solved: list[str] = []
    modules: dict[str, str] = {}
    for task in NOTEBOOKS[notebook]:
        module, node = _function(_module(package / "__init__.py", package), task, package)
        where = module.path.resolve().relative_to(package.resolve().parent).as_posix()
        modules.setdefault(where, module.text)
        defined.add(task)
        answer = _solution_source(task, defined, package)
        solved.append(answer)
        functions[task] = {_owner(where): textwrap.dedent(module.source(node)), _owner(SOLVE): answer}
    whole = {_owner(where): text for where, text in modules.items()}
    whole[_owner(SOLVE)] = "\n\n".join(solved)
    return ReferenceCode(notebook, functions, whole)


def imported_reference(notebook: str) -> ReferenceCode:
    """The reference's documents for ``notebook``, from the imported reference and ``jgrade
    solve`` itself."""
    import reference
    from grader.course import solve

    defined = set(solve.GIVEN)
    functions: dict = {}
    solved: list[str] = []
    modules: dict[str, str] = {}
    for task in NOTEBOOKS[notebook]:
        func = getattr(reference, task)
        module = Path(inspect.getsourcefile(func)).resolve()
        where = module.relative_to(ROOT).as_posix()
        modules.setdefault(where, module.read_text(encoding="utf-8"))
        defined.add(task)
        answer = solve.solution_source(task, defined)
        solved.append(answer)
        functions[task] = {_owner(where): textwrap.dedent(inspect.getsource(func)), _owner(SOLVE): answer}
    whole = {_owner(where): text for where, text in modules.items()}
    whole[_owner(SOLVE)] = "\n\n".join(solved)
    return ReferenceCode(notebook, functions, whole)


# --- a module, read and compiled, not run ------------------------------------------------------

@dataclass(frozen=True)
class _Binding:
    """What a top-level name of a module is bound to: ``kind`` one of ``module`` (``target`` its
    name), ``from`` (``target`` a module's name, ``name`` the name imported from it), ``function``
    (``node``), ``value`` (``value``, a literal), ``other`` (a class, ``__future__``'s feature:
    nothing ``jgrade solve`` copies), ``unsure``."""

    kind: str
    target: str = ""
    name: str = ""
    node: ast.AST | None = None
    value: object = None


class _Module:
    """A module's file, read and parsed (and, ``compiled``, compiled: what :meth:`code_of` needs;
    a library's module is only read for its bindings)."""

    def __init__(self, path: Path, name: str, compiled: bool = True):
        self.path, self.name = path, name
        self.text = path.read_text(encoding="utf-8")
        self.lines = [line + "\n" for line in self.text.split("\n")]
        self.lines[-1] = self.lines[-1][:-1]
        if not self.lines[-1]:
            self.lines.pop()
        tree = ast.parse(self.text, str(path))
        self.code = compile(tree, str(path), "exec", dont_inherit=True) if compiled else None
        self.bindings: dict[str, _Binding] = {}
        self._sources: dict[int, str] = {}
        for statement in tree.body:
            for name, binding in _bound(statement, self):
                self.bindings[name] = _Binding("unsure") if name in self.bindings else binding

    def source(self, node: ast.AST) -> str:
        """``inspect.getsource`` of the function defined by ``node``."""
        if node.lineno not in self._sources:
            self._sources[node.lineno] = "".join(inspect.getblock(self.lines[node.lineno - 1:]))
        return self._sources[node.lineno]

    def code_of(self, node: ast.AST) -> types.CodeType:
        for const in self.code.co_consts:
            if isinstance(const, types.CodeType) and const.co_name == node.name and const.co_firstlineno == node.lineno:
                return const
        raise Unsure(node.name)


def _bound(statement: ast.stmt, module: _Module):
    """``(name, binding)`` for each name a top-level ``statement`` binds."""
    if isinstance(statement, ast.Import):
        for alias in statement.names:
            if alias.asname:
                yield alias.asname, _Binding("module", alias.name)
            else:
                top = alias.name.split(".")[0]
                yield top, _Binding("module", top)
    elif isinstance(statement, ast.ImportFrom):
        if statement.level > 1 or any(a.name == "*" for a in statement.names):
            for alias in statement.names:
                yield alias.asname or alias.name, _Binding("unsure")
            return
        if statement.module == "__future__":
            for alias in statement.names:
                yield alias.asname or alias.name, _Binding("other")
            return
        package = module.name if module.path.name == "__init__.py" else module.name.rpartition(".")[0]
        source = (f"{package}.{statement.module}" if statement.module else package) if statement.level else statement.module
        for alias in statement.names:
            yield alias.asname or alias.name, _Binding("from", source, alias.name)
    elif isinstance(statement, (ast.FunctionDef, ast.AsyncFunctionDef)):
        yield statement.name, _Binding("unsure") if statement.decorator_list else _Binding("function", node=statement)
    elif isinstance(statement, ast.ClassDef):
        yield statement.name, _Binding("other", node=statement) if not statement.decorator_list else _Binding("unsure")
    elif isinstance(statement, (ast.Assign, ast.AnnAssign)) and statement.value is not None:
        targets = statement.targets if isinstance(statement, ast.Assign) else [statement.target]
        try:
            value = _Binding("value", value=ast.literal_eval(statement.value))
        except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
            value = _Binding("unsure")
        for target in targets:
            if isinstance(target, ast.Name):
                yield target.id, value if len(targets) == 1 else _Binding("unsure")
            else:
                for node in ast.walk(target):
                    if isinstance(node, ast.Name):
                        yield node.id, _Binding("unsure")
    elif isinstance(statement, ast.Expr) and isinstance(statement.value, ast.Constant):
        return  # a docstring
    else:  # anything else that binds a name binds it in a way only running it tells
        for node in ast.walk(statement):
            if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
                yield node.id, _Binding("unsure")
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                yield node.name, _Binding("unsure")
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                for alias in node.names:
                    yield (alias.asname or alias.name).split(".")[0], _Binding("unsure")


@lru_cache(maxsize=None)
def _module(path: Path, package: Path = PACKAGE) -> _Module:
    """The module of the reference ``package`` in ``path``, read once."""
    name = ".".join(path.relative_to(package.parent).with_suffix("").parts)
    return _Module(path, name.removesuffix(".__init__"))


def _reference_module(name: str, package: Path) -> _Module | None:
    """The reference's module called ``name`` (``reference.rigid_motion``), if it is one."""
    top, _, rest = name.partition(".")
    if top != package.name:
        return None
    path = package.joinpath(*rest.split(".")) if rest else package
    if path.is_dir():
        path = path / "__init__.py"
    else:
        path = path.with_suffix(".py")
    if not path.is_file():
        raise Unsure(name)
    return _module(path, package)


def _resolve(module: _Module, name: str, package: Path, depth: int = 0) -> tuple[_Module, _Binding]:
    """What ``name`` is in ``module``, imports of the reference's own names followed."""
    binding = module.bindings[name]
    if binding.kind == "unsure" or depth > 20:
        raise Unsure(name)
    if binding.kind == "from":
        inner = _reference_module(binding.target, package)
        if inner is None:
            return module, binding
        if binding.name in inner.bindings:
            return _resolve(inner, binding.name, package, depth + 1)
        submodule = _reference_module(f"{binding.target}.{binding.name}", package)  # from . import x
        return module, _Binding("module", submodule.name)
    return module, binding


def _function(module: _Module, name: str, package: Path) -> tuple[_Module, ast.AST]:
    where, binding = _resolve(module, name, package)
    if binding.kind != "function":
        raise Unsure(name)
    return where, binding.node


def _library_function(module: str, name: str) -> bool:
    """Whether ``name`` in the library module ``module`` is a plain function defined there (its
    ``__module__`` that module, its ``__name__`` ``name``), from the module itself when it is
    imported, else from its file (found, not imported); ``Unsure`` when neither tells."""
    if _consulted is not None:
        _consulted.append(module)
    loaded = sys.modules.get(module)
    if loaded is not None:
        value = getattr(loaded, name, None)
        if isinstance(value, types.FunctionType) and value.__module__ == module and value.__name__ == name:
            return True
        if isinstance(value, type):
            return False  # a class: jgrade solve copies nothing of it
        raise Unsure(f"{module}.{name}")
    parts = module.split(".")
    spec = importlib.machinery.PathFinder.find_spec(parts[0])
    for i in range(1, len(parts)):
        if spec is None or not spec.submodule_search_locations:
            raise Unsure(module)
        spec = importlib.machinery.PathFinder.find_spec(".".join(parts[:i + 1]), spec.submodule_search_locations)
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        raise Unsure(module)
    found = _library_module(spec.origin, module).bindings.get(name)
    if found is not None and found.kind == "function":
        return True
    if found is not None and found.kind == "other" and isinstance(found.node, ast.ClassDef):
        return False  # a class: jgrade solve copies nothing of it
    raise Unsure(f"{module}.{name}")


@lru_cache(maxsize=None)
def _library_module(origin: str, module: str) -> _Module:
    """The library module ``module``'s file ``origin``, read once for its bindings (not compiled:
    nothing of it is run or copied)."""
    return _Module(Path(origin), module, compiled=False)


@lru_cache(maxsize=None)
def _names(code: types.CodeType) -> frozenset[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return frozenset(names)


@lru_cache(maxsize=None)
def _default_names(source: str) -> frozenset[str]:
    node = ast.parse(textwrap.dedent(source)).body[0]
    defaults = [*node.args.defaults, *[d for d in node.args.kw_defaults if d is not None]]
    return frozenset(n.id for d in defaults for n in ast.walk(d) if isinstance(n, ast.Name))


def _solution_source(name: str, defined: set[str], package: Path) -> str:
    """:func:`grader.course.solve.solution_source`, from the files."""
    imports, blocks = _dependencies(name, defined, package)
    module, node = _function(_module(package / "__init__.py", package), name, package)
    body = textwrap.dedent(module.source(node))
    parts = [
        f"# YOUR ANSWER: {name}\n# Solution: the reference implementation, with the helpers it uses.\n",
        "from __future__ import annotations\n",
        "\n".join(imports) + "\n",
        *(b + "\n" for b in blocks),
        body,
    ]
    return "\n".join(p.rstrip("\n") + "\n" for p in parts if p.strip()).rstrip() + "\n"


def _dependencies(name: str, defined: set[str], package: Path) -> tuple[list[str], list[str]]:
    """``grader.course.solve._dependencies``, each value read from the files instead of the
    module's globals."""
    imports: dict[str, str] = {}
    blocks: list[str] = []
    seen: set[str] = set()

    def visit(module: _Module, node: ast.AST) -> None:
        source = module.source(node)
        for ref_name in sorted(_names(module.code_of(node)) | _default_names(source)):
            if ref_name in seen or ref_name == node.name or ref_name.startswith("__"):
                continue
            if ref_name not in module.bindings:  # a builtin, or an attribute's name: not a global
                continue
            where, value = _resolve(module, ref_name, package)
            if value.kind == "module":
                seen.add(ref_name)
                imports[ref_name] = f"import {ref_name}" if value.target == ref_name else \
                    f"import {value.target} as {ref_name}"
            elif ref_name in defined and ref_name != name:
                continue
            elif value.kind == "function":
                seen.add(ref_name)
                visit(where, value.node)
                blocks.append(textwrap.dedent(where.source(value.node)))
            elif value.kind == "from":  # a library's name
                if _library_function(value.target, value.name):
                    seen.add(ref_name)
                    alias = "" if value.name == ref_name else f" as {ref_name}"
                    imports[ref_name] = f"from {value.target} import {value.name}{alias}"
            elif value.kind == "value":
                v = value.value
                if isinstance(v, (int, float, str, tuple, frozenset)) and not isinstance(v, bool):
                    seen.add(ref_name)
                    blocks.append(f"{ref_name} = {v!r}\n")

    seen.add(name)
    module, node = _function(_module(package / "__init__.py", package), name, package)
    try:
        visit(module, node)
    finally:
        del visit  # it refers to itself: a reference cycle, which a run leaves none of
    return [imports[k] for k in sorted(imports)], blocks

