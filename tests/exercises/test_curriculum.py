"""The contract (``docs/CURRICULUM.md``) and the declarations agree: the same notebooks with the
same titles, the same graded functions in the same order, the same signatures.

The curriculum is read as it is written: a notebook is a heading ``## Notebook NN — title``, and
its graded functions are the rows of the table under it whose first column is a signature in a
code span, ``| `skew(w)` | ... |``.
"""

from __future__ import annotations

import ast
import inspect
import re
from pathlib import Path

import pytest

from exercises.catalog import EXERCISES

CURRICULUM = Path(__file__).resolve().parents[2] / "docs" / "CURRICULUM.md"

HEADING = re.compile(r"^## Notebook (\d+) — (.+?)\s*$")
ROW = re.compile(r"^\|\s*`([^`]*)`\s*\|")


def notebooks(text: str) -> list[tuple[str, str, list[str]]]:
    """``(number, title, signatures)`` of each notebook section, in the order written."""
    found: list[tuple[str, str, list[str]]] = []
    inside = False
    for line in text.splitlines():
        if line.startswith("## "):
            heading = HEADING.match(line)
            inside = heading is not None
            if inside:
                found.append((heading.group(1), heading.group(2), []))
        elif inside and (row := ROW.match(line)):
            found[-1][2].append(row.group(1))
    return found


def parameters(signature: str) -> tuple[str, list[tuple[str, str, object]]]:
    """``name(a, b=1.0, *, c=None)`` as ``(name, [(parameter, kind, default), ...])``; a
    parameter without a default has ``inspect.Parameter.empty``."""
    tree = ast.parse(f"def {signature}: pass")
    (node,) = tree.body
    args = node.args
    positional = [*args.posonlyargs, *args.args]
    defaults = [inspect.Parameter.empty] * (len(positional) - len(args.defaults)) + [
        ast.literal_eval(d) for d in args.defaults]
    out = [(a.arg, "positional", d) for a, d in zip(positional, defaults)]
    if args.vararg:
        out.append((args.vararg.arg, "*args", inspect.Parameter.empty))
    out += [(a.arg, "keyword-only", inspect.Parameter.empty if d is None else ast.literal_eval(d))
            for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    if args.kwarg:
        out.append((args.kwarg.arg, "**kwargs", inspect.Parameter.empty))
    return node.name, out


KINDS = {
    inspect.Parameter.POSITIONAL_ONLY: "positional",
    inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional",
    inspect.Parameter.VAR_POSITIONAL: "*args",
    inspect.Parameter.KEYWORD_ONLY: "keyword-only",
    inspect.Parameter.VAR_KEYWORD: "**kwargs",
}


def declared_parameters(func) -> list[tuple[str, str, object]]:
    return [(p.name, KINDS[p.kind], p.default) for p in inspect.signature(func).parameters.values()]


def disagreements(text: str, exercises=EXERCISES) -> list[str]:
    """Every way ``text`` and the declarations differ, in words (empty when they agree)."""
    problems: list[str] = []
    written = {number: (title, signatures) for number, title, signatures in notebooks(text)}
    numbers = [number for number, _, _ in notebooks(text)]
    if len(set(numbers)) != len(numbers):
        problems.append(f"a notebook heading appears twice: {numbers}")
    declared = {ex.name.split("_", 1)[0]: ex for ex in exercises.values()}
    if numbers != sorted(numbers):
        problems.append(f"notebooks out of order: {numbers}")
    for number in sorted(set(written) - set(declared)):
        problems.append(f"Notebook {number} is in the curriculum but no exercise declares it")
    for number, ex in declared.items():
        if number not in written:
            problems.append(f"{ex.name} ({ex.title!r}) is declared but has no '## Notebook {number}' heading")
            continue
        title, signatures = written[number]
        if title != ex.title:
            problems.append(f"Notebook {number}: the curriculum's title {title!r}, the exercise's {ex.title!r}")
        by_name = {}
        for signature in signatures:
            try:
                name, params = parameters(signature)
            except (SyntaxError, ValueError) as exc:
                problems.append(f"Notebook {number}: `{signature}` is not a signature ({exc})")
                continue
            by_name[name] = params
        tasks = [t.name for t in ex.tasks]
        if list(by_name) != tasks:
            missing = [n for n in tasks if n not in by_name]
            extra = [n for n in by_name if n not in tasks]
            problems.append(f"Notebook {number}: the curriculum lists {list(by_name)}, {ex.name} declares {tasks}"
                            + (f"; not in the curriculum: {missing}" if missing else "")
                            + (f"; not declared: {extra}" if extra else ""))
        for task in ex.tasks:
            if task.name in by_name and by_name[task.name] != declared_parameters(task.reference):
                problems.append(f"{task.name}: the curriculum's parameters {by_name[task.name]}, "
                                f"the reference's {declared_parameters(task.reference)}")
    return problems


@pytest.fixture(scope="module")
def text() -> str:
    return CURRICULUM.read_text(encoding="utf-8")


def test_the_curriculum_and_the_declarations_agree(text):
    assert disagreements(text) == []


def test_every_declared_task_is_read_from_the_curriculum(text):
    """The parser sees all of it: as many notebooks and functions as are declared."""
    sections = notebooks(text)
    assert len(sections) == len(EXERCISES)
    assert sum(len(s) for _, _, s in sections) == sum(len(ex.tasks) for ex in EXERCISES.values())


def test_the_signature_parser_reads_defaults_and_kinds():
    assert parameters("is_singular(J, tol=1e-9)") == ("is_singular", [("J", "positional", inspect.Parameter.empty),
                                                                     ("tol", "positional", 1e-9)])
    assert parameters("f(a, *, b=None)")[1][1] == ("b", "keyword-only", None)


def _edited(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_a_function_missing_from_the_curriculum_is_reported(text):
    row = next(line for line in text.splitlines() if line.startswith("| `unskew(S)`"))
    problems = disagreements(_edited(text, row + "\n", ""))
    assert problems == ["Notebook 01: the curriculum lists ['skew', 'point_velocity', 'point_velocity_in_base'], "
                        "01_rigid_motion declares ['skew', 'unskew', 'point_velocity', 'point_velocity_in_base']; "
                        "not in the curriculum: ['unskew']"]


def test_a_function_the_declarations_lack_is_reported(text):
    row = next(line for line in text.splitlines() if line.startswith("| `tip_twist("))
    problems = disagreements(_edited(text, row, row + "\n| `tip_wrench(dh, q)` | made up |"))
    assert len(problems) == 1 and "not declared: ['tip_wrench']" in problems[0]


def test_functions_out_of_order_are_reported(text):
    a = next(line for line in text.splitlines() if line.startswith("| `skew(w)`"))
    b = next(line for line in text.splitlines() if line.startswith("| `unskew(S)`"))
    problems = disagreements(_edited(text, f"{a}\n{b}", f"{b}\n{a}"))
    assert len(problems) == 1 and problems[0].startswith("Notebook 01: the curriculum lists ['unskew', 'skew'")


def test_a_different_default_or_parameter_is_reported(text):
    problems = disagreements(_edited(text, "`is_singular(J, tol=1e-9)`", "`is_singular(J, tol=1e-6)`"))
    assert len(problems) == 1 and problems[0].startswith("is_singular: the curriculum's parameters")
    problems = disagreements(_edited(text, "`tool_jacobian(dh, joint_types, q, p_tool)`",
                                     "`tool_jacobian(dh, joint_types, q, p_ne)`"))
    assert len(problems) == 1 and problems[0].startswith("tool_jacobian: the curriculum's parameters")


def test_a_notebook_missing_or_retitled_is_reported(text):
    heading = next(line for line in text.splitlines() if line.startswith("## Notebook 04"))
    assert disagreements(_edited(text, heading, "## Notebook 04 — Other frames")) == [
        "Notebook 04: the curriculum's title 'Other frames', the exercise's "
        "'Jacobians in other frames, and at the end-effector'"]
    problems = disagreements(_edited(text, heading, "## Jacobians in other frames"))
    assert problems == ["04_jacobian_frames ('Jacobians in other frames, and at the end-effector') is declared "
                        "but has no '## Notebook 04' heading"]


def test_a_notebook_no_exercise_declares_is_reported(text):
    problems = disagreements(text + "\n## Notebook 07 — Dynamics\n\n| function | returns |\n| --- | --- |\n"
                                    "| `mass_matrix(dh, q)` | made up |\n")
    assert problems == ["Notebook 07 is in the curriculum but no exercise declares it"]
