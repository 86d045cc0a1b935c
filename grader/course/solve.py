"""``jgrade solve``: solution notebooks, each answer cell filled with the reference's own code.

The code is taken from ``reference/`` at the moment of solving, so a solution cannot drift from
the reference. A reference function may lean on private helpers (argument checks, say); those
are copied in too, so each answer cell runs on its own in the notebook.
"""

from __future__ import annotations

import ast
import builtins
import inspect
import textwrap
import types
from pathlib import Path

import reference

from grader.course import cells

#: Names the notebook itself provides: the given cell's helpers.
GIVEN = frozenset({"fk_all", "dh_transform", "draw_robot", "draw_planar"})


def solution_source(name: str, defined: set[str]) -> str:
    """The source of an answer cell for the graded function ``name``.

    ``defined`` holds names the notebook already has (the given helpers and the notebook's
    graded functions); everything else the reference function needs is included.
    """
    imports, blocks = _dependencies(name, defined)
    body = textwrap.dedent(inspect.getsource(getattr(reference, name)))
    parts = [
        f"# YOUR ANSWER: {name}\n# Solution: the reference implementation, with the helpers it uses.\n",
        "from __future__ import annotations\n",
        "\n".join(imports) + "\n",
        *(b + "\n" for b in blocks),
        body,
    ]
    return "\n".join(p.rstrip("\n") + "\n" for p in parts if p.strip()).rstrip() + "\n"


def solution_region(name: str, defined: set[str]) -> str:
    """The reference's answer for ``name`` as the inside of an answer cell's own function.

    The body of the reference function (what follows its docstring, comments kept), indented as
    the body of the answer cell's ``def``; then, at the cell's top level, the imports, constants
    and helpers it uses (``defined`` as for :func:`solution_source`), their type annotations
    removed, since a notebook cell cannot start with ``from __future__ import annotations``
    where the answer's signature and docstring come first. This is what an nbgrader source
    notebook holds between its solution markers.

    Examples
    --------
    >>> print(solution_region("unskew", {"unskew"}).splitlines()[0])
        S = as_array(S, "S", (3, 3))
    """
    imports, blocks = _dependencies(name, defined)
    source = textwrap.dedent(inspect.getsource(getattr(reference, name)))
    node = ast.parse(source).body[0]
    first = node.body[1] if ast.get_docstring(node) is not None and len(node.body) > 1 else node.body[0]
    start = node.body[0].end_lineno if first is not node.body[0] else first.lineno - 1
    body = "\n".join(source.splitlines()[start:]).strip("\n")
    helpers = [_without_annotations(b).rstrip("\n") for b in blocks]
    if not imports and not helpers:
        return body + "\n"
    used = [f"# What {name} uses from the reference implementation:", *(["\n".join(imports)] if imports else []),
            *helpers]
    return body + "\n\n\n" + "\n\n\n".join(used) + "\n"


def _dependencies(name: str, defined: set[str]) -> tuple[list[str], list[str]]:
    """The import lines and the blocks (helper functions, constants) that the reference's ``name``
    needs beyond ``defined``, helpers before the functions that use them."""
    func = getattr(reference, name)
    imports: dict[str, str] = {}
    blocks: list[str] = []
    seen: set[str] = set()

    def visit(f: types.FunctionType) -> None:
        for ref_name in sorted(_names(f.__code__) | _default_names(f)):
            if ref_name in seen or ref_name == f.__name__ or ref_name.startswith("__"):
                continue
            if ref_name in f.__globals__:
                value = f.__globals__[ref_name]
            elif hasattr(builtins, ref_name):
                continue
            else:
                continue  # an attribute name, not a global
            if isinstance(value, types.ModuleType):
                seen.add(ref_name)
                if value.__name__ == ref_name:
                    imports[ref_name] = f"import {ref_name}"
                else:
                    imports[ref_name] = f"import {value.__name__} as {ref_name}"
            elif ref_name in defined and ref_name != name:
                continue
            elif isinstance(value, types.FunctionType) and value.__module__.startswith("reference"):
                seen.add(ref_name)
                visit(value)
                blocks.append(textwrap.dedent(inspect.getsource(value)))
            elif isinstance(value, types.FunctionType) and not value.__module__.startswith("reference"):
                seen.add(ref_name)  # a library's function (SymPy's TR10i, say)
                alias = "" if value.__name__ == ref_name else f" as {ref_name}"
                imports[ref_name] = f"from {value.__module__} import {value.__name__}{alias}"
            elif isinstance(value, (int, float, str, tuple, frozenset)) and not isinstance(value, bool):
                seen.add(ref_name)
                blocks.append(f"{ref_name} = {value!r}\n")

    seen.add(name)
    visit(func)
    return [imports[k] for k in sorted(imports)], blocks


def _without_annotations(source: str) -> str:
    r"""``source`` with the type annotations of its functions' parameters and results removed,
    everything else (comments, layout) as it was.

    Examples
    --------
    >>> print(_without_annotations("def f(x: int, *a: str, k: float = 1.0) -> bool:  # f\n    return x"))
    def f(x, *a, k=1.0):  # f
        return x
    """
    lines = source.splitlines(keepends=True)
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line))

    def at(lineno: int, col: int) -> int:
        return starts[lineno - 1] + len(lines[lineno - 1].encode()[:col].decode())

    cuts: list[tuple[int, int, str]] = []  # (begin, end, what replaces source[begin:end])
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        a = node.args
        for arg in [*a.posonlyargs, *a.args, *a.kwonlyargs, *(x for x in (a.vararg, a.kwarg) if x)]:
            if arg.annotation is not None:
                end = at(arg.annotation.end_lineno, arg.annotation.end_col_offset)
                default = source.startswith(" = ", end)  # "k: float = 1.0" becomes "k=1.0"
                cuts.append((at(arg.lineno, arg.col_offset) + len(arg.arg), end + 3 * default, "=" * default))
        if getattr(node, "returns", None) is not None:
            end = at(node.returns.end_lineno, node.returns.end_col_offset)
            arrow = source.rindex("->", 0, at(node.returns.lineno, node.returns.col_offset))
            cuts.append((len(source[:arrow].rstrip()), end, ""))
    for begin, end, instead in sorted(cuts, reverse=True):
        source = source[:begin] + instead + source[end:]
    return source


def solve_notebook(nb, exercise) -> object:
    """Fill every answer cell. A graded function answered earlier in the notebook is used as
    it stands; one answered later is copied in as a helper, since it does not exist yet."""
    defined = set(GIVEN)
    for cell in nb.cells:
        if cells.role(cell) == "answer":
            name = cells.function_of(cell)
            cell.source = solution_source(name, defined | {name})
            defined.add(name)
    return nb


def main(*, out: Path, source: Path = cells.NOTEBOOKS_DIR) -> int:
    """Write the solved notebooks to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    count = 0
    for path, exercise in cells.course_notebooks(source):
        nb = solve_notebook(cells.refresh(cells.read(path), exercise), exercise)
        cells.write(nb, out / path.name)
        count += 1
    print(f"solved {count} notebooks into {out}")
    return 0


def _default_names(f: types.FunctionType) -> set[str]:
    """Names used in the default values of ``f``'s parameters (evaluated where it is defined)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(f)))
    node = tree.body[0]
    defaults = [*node.args.defaults, *[d for d in node.args.kw_defaults if d is not None]]
    return {n.id for d in defaults for n in ast.walk(d) if isinstance(n, ast.Name)}


def _names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return names
