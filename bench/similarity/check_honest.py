"""Check the copy-detection benchmark's honest students: right answers, written as students would.

An honest student is a folder ``bench/similarity/honest/<student>/`` of six files, one per notebook
(``01_rigid_motion.py`` ...), each holding one top-level ``def`` per graded function of that notebook,
with the stub's name and signature, and nothing else at the top level (comments aside). This script

1. reads each file and says what is wrong with its shape (a missing or extra function, a different
   signature, a module-level statement that the notebook would never see);
2. runs every public check of the released notebook on the student's functions, in this process;
3. writes the student's notebooks, each answer cell filled the way
   :func:`grader.course.styles.student_notebook` fills it, to ``<class>/<student>/<notebook>.ipynb``;
4. grades them with ``jgrade grade`` on hidden cases and reads the scores back.

A student is right when every public check passes and every notebook scores full marks.

Examples
--------
Build the release, then check two students with a throw-away secret::

    .venv/bin/jgrade release --out /tmp/release
    .venv/bin/python bench/similarity/check_honest.py --release /tmp/release \\
        --class-dir /tmp/class --out /tmp/graded --secret-file /tmp/secret s11 s12
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import io
import json
import subprocess
import sys
import time
import types
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from grader.course import cells  # noqa: E402
from grader.course.styles import student_notebook  # noqa: E402

HONEST = HERE / "honest"
NOTEBOOKS = ("01_rigid_motion", "02_velocity_propagation", "03_explicit_jacobian", "04_jacobian_frames",
             "05_representations", "06_singularities")


@dataclass(frozen=True)
class Problem:
    """Something wrong with one student's notebook, in words for the benchmark's author."""

    student: str
    notebook: str
    message: str

    def __str__(self) -> str:
        return f"{self.student}/{self.notebook}: {self.message}"


@dataclass(frozen=True)
class Score:
    """One graded notebook as ``jgrade grade`` scored it."""

    student: str
    notebook: str
    points: float
    out_of: float
    lost: tuple[str, ...] = ()

    @property
    def full(self) -> bool:
        return self.points >= self.out_of > 0


@dataclass
class Report:
    """Everything the check found: problems before grading, and the grades."""

    problems: list[Problem] = field(default_factory=list)
    scores: list[Score] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems and bool(self.scores) and all(s.full for s in self.scores)


def stubs(released_nb) -> dict[str, ast.FunctionDef]:
    """``{task: def}``: the stub of every answer cell of a released notebook, parsed.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> cell = nbformat.v4.new_code_cell("def f(x):\\n    raise NotImplementedError")
    >>> cell.metadata["jacobian"] = {"role": "answer", "function": "f"}
    >>> nb.cells.append(cell)
    >>> list(stubs(nb))
    ['f']
    """
    found = {}
    for cell in released_nb.cells:
        task = cells.function_of(cell)
        if cells.role(cell) == "answer" and task:
            tree = ast.parse(cell.source)
            found[task] = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == task)
    return found


def student_answers(path: Path, stub_defs: dict[str, ast.FunctionDef]) -> tuple[dict[str, str], list[str]]:
    """The ``{task: source}`` of one student file, and what is wrong with its shape.

    Examples
    --------
    >>> import tempfile
    >>> stub = ast.parse("def f(x, y=None):\\n    raise NotImplementedError").body[0]
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "nb.py"
    ...     _ = p.write_text("# s99: test\\nK = 2\\ndef f(x, y=None):\\n    return x\\n")
    ...     answers, wrong = student_answers(p, {"f": stub})
    >>> sorted(answers), wrong
    (['f'], ['a module-level statement at line 2 (the notebook never sees it): K = 2'])
    """
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    tree = ast.parse(text, filename=str(path))
    answers: dict[str, str] = {}
    wrong: list[str] = []
    if not lines or not lines[0].startswith("#"):
        wrong.append("the first line is not a comment naming the student's personality")
    for node in tree.body:
        if not isinstance(node, ast.FunctionDef):
            wrong.append(f"a module-level statement at line {node.lineno} (the notebook never sees it): "
                         f"{ast.get_source_segment(text, node).splitlines()[0]}")
            continue
        if node.name not in stub_defs:
            wrong.append(f"{node.name} is not a graded function of this notebook")
            continue
        if ast.dump(node.args) != ast.dump(stub_defs[node.name].args):
            wrong.append(f"{node.name}'s signature differs from the stub's")
        first = (node.decorator_list[0].lineno if node.decorator_list else node.lineno) - 1
        answers[node.name] = "".join(lines[first:node.end_lineno])
    wrong += [f"{task} is missing" for task in stub_defs if task not in answers]
    return answers, wrong


def public_check_failures(nb) -> list[str]:
    """Run a filled-in notebook's setup, given, checks and answer cells here, then every check cell:
    the reports of the checks that fail (empty when all pass)."""
    module = types.ModuleType("__honest_notebook__")    # registered, as __main__ is in a kernel (dataclasses need it)
    sys.modules[module.__name__] = module
    namespace = module.__dict__
    namespace["display"] = print
    failures: list[str] = []
    for cell in nb.cells:
        if cell.cell_type != "code" or cells.role(cell) not in ("setup", "given", "checks", "answer", "check"):
            continue
        source = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith("%"))
        if cells.role(cell) == "setup":
            source = source.replace("import matplotlib.pyplot as plt", "")
        out = io.StringIO()
        try:
            with contextlib.redirect_stdout(out):
                exec(compile(source, f"<{cells.role(cell)} {cells.function_of(cell) or ''}>", "exec"), namespace)
        except Exception as err:  # a failed check raises PublicCheckFailed; an answer may raise anything
            failures.append(f"{cells.role(cell)} cell of {cells.function_of(cell)}: {type(err).__name__}: {err}\n"
                            + out.getvalue())
    return failures


def build(students: list[str], release: Path, class_dir: Path, honest: Path = HONEST) -> list[Problem]:
    """Write every student's notebooks into ``class_dir`` and run their public checks."""
    problems: list[Problem] = []
    for student in students:
        for notebook in NOTEBOOKS:
            released = cells.read(release / f"{notebook}.ipynb")
            path = honest / student / f"{notebook}.py"
            if not path.exists():
                problems.append(Problem(student, notebook, f"{path} does not exist"))
                continue
            answers, wrong = student_answers(path, stubs(released))
            problems += [Problem(student, notebook, w) for w in wrong]
            nb = student_notebook(released, answers)
            problems += [Problem(student, notebook, f) for f in public_check_failures(nb)]
            cells.write(nb, class_dir / student / f"{notebook}.ipynb")
    return problems


def grade(class_dir: Path, out: Path, secret_file: Path, students: list[str]) -> int:
    """Grade the class folder's notebooks of ``students`` with ``jgrade grade`` (``--force``: always afresh);
    its exit status. A run that fails after scoring (writing a feedback page, say) has still written
    every notebook's result, so the caller reads the results either way."""
    jgrade = Path(sys.executable).parent / "jgrade"
    return subprocess.run([str(jgrade), "grade", *[str(class_dir / s) for s in students], "--out", str(out),
                           "--secret-file", str(secret_file), "--new-secret", "--workers", "1", "--force"],
                          cwd=ROOT).returncode


def read_scores(out: Path, students: list[str], since: float = 0.0) -> list[Score]:
    """The score of every notebook of ``students``, from the results ``jgrade grade`` wrote
    (``out/<student>/<notebook>.json``) at or after the time ``since``, with the tasks that lost points."""
    scores = []
    for student in students:
        for notebook in NOTEBOOKS:
            path = out / student / f"{notebook}.json"
            if not path.exists() or path.stat().st_mtime < since:
                scores.append(Score(student, notebook, 0.0, 0.0, ("not graded in this run",)))
                continue
            result = json.loads(path.read_text(encoding="utf-8"))
            lost = tuple(f"{t['name']} {t['passed']}/{t['total']} cases" for t in result["tasks"]
                         if t["score"] < t["max_score"])
            if result.get("error"):
                lost += (str(result["error"]),)
            scores.append(Score(student, notebook, float(result["score"]), float(result["max_score"]), lost))
    return scores


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("students", nargs="+", help="student folders under bench/similarity/honest (s11 ...)")
    parser.add_argument("--release", type=Path, required=True, help="the folder of `jgrade release`")
    parser.add_argument("--class-dir", type=Path, required=True, help="where to write <student>/<notebook>.ipynb")
    parser.add_argument("--out", type=Path, required=True, help="the results folder of `jgrade grade`")
    parser.add_argument("--secret-file", type=Path, required=True, help="the secret to grade with (created if absent)")
    parser.add_argument("--no-grade", action="store_true", help="only the shape and the public checks")
    args = parser.parse_args(argv)

    report = Report(problems=build(args.students, args.release, args.class_dir))
    for problem in report.problems:
        print("PROBLEM", problem)
    if args.no_grade:
        print("public checks:", "all pass" if not report.problems else f"{len(report.problems)} problem(s)")
        return 0 if not report.problems else 1
    started = time.time()
    status = grade(args.class_dir, args.out, args.secret_file, args.students)
    if status:
        print(f"WARNING: jgrade grade exited with status {status}; reading the results it wrote")
    report.scores = read_scores(args.out, args.students, since=started)
    for s in sorted(report.scores, key=lambda s: (s.student, s.notebook)):
        print(f"{s.student} {s.notebook:26s} {s.points:g}/{s.out_of:g}"
              + ("" if s.full else "   <-- NOT FULL: " + "; ".join(s.lost)))
    print("ALL FULL MARKS" if report.ok else "NOT ALL RIGHT")
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
