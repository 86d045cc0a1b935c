"""The code that is compared: a student's own, the released notebook's, and the reference's.

A student's own code in a notebook is every code cell that is not a cell of the released
notebook, as it stands or once what is not compared is taken out (comments, strings, layout:
:func:`~grader.similarity.compare.strip_ignored`): their answer cells and the cells they added
or changed. Each top-level ``def`` of a graded function is that function's code (two of them are
joined, in order); the rest is the student's other code. The notebook's document is all of it,
in cell order.

Nothing of the submission is trusted: not the cells' metadata (a function is found by its
``def``, the metadata is only used for a cell that does not parse), not its line ends (a line
ends where Python ends it), not its size (the limits apply to the code that is compared, once
names, strings, comments and layout are taken out: :func:`~grader.similarity.compare.normalise`;
what they leave out is said), not its names (they are shown escaped, never used as paths).
"""

from __future__ import annotations

import ast
import hashlib
import inspect
import textwrap
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from exercises.catalog import EXERCISES
from exercises.spec import Exercise

import reference

from grader.course import cells, solve
from grader.layout import NOTEBOOKS_DIR, ROOT
from grader.options import SimilarityOptions
from grader.similarity.compare import normalise, strip_ignored

#: What a notebook's own document is called beside its functions' (never a task's name).
WHOLE = ""
#: The file name of the reference's documents taken from the ``jgrade solve`` notebooks.
SOLVE = "jgrade solve"


def clean(text: str) -> str:
    """``text`` with what cannot be written as UTF-8 (a lone surrogate from a notebook's JSON, a
    folder name's undecodable byte) replaced by ``?``."""
    return text.encode("utf-8", "replace").decode("utf-8")


def digest(text: str) -> str:
    """A document's identity: the SHA-256 of its text, shortened (80 bits: no two documents of a
    course collide)."""
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:20]


@dataclass(frozen=True)
class Owner:
    """Whose a document is: a student's file, or the reference (``is_reference``)."""

    name: str
    file: str = ""
    is_reference: bool = False

    @property
    def label(self) -> str:
        """How the page names it: ``ada (01_rigid_motion.ipynb)``, or the reference's file."""
        return self.file if self.is_reference else f"{self.name} ({self.file})" if self.file else self.name


@dataclass
class StudentCode:
    """A student's own code in one course notebook.

    Attributes
    ----------
    owner : Owner
        The student, and the file's name as handed in.
    notebook : str
        The course notebook it is (an exercise's name).
    functions : dict
        ``{task: source}``: the ``def`` of each graded function the student wrote.
    whole : str
        All of the student's own code in the notebook, in cell order.
    left_out : list of str
        What was left out of it, in words (long lines, a cut).
    """

    owner: Owner
    notebook: str
    functions: dict[str, str] = field(default_factory=dict)
    whole: str = ""
    left_out: list[str] = field(default_factory=list)


@lru_cache(maxsize=None)
def released_cells(notebook: str, source: Path = NOTEBOOKS_DIR) -> tuple[frozenset[str], frozenset[str]]:
    """The code cells of the released notebook, as they are and as :func:`strip_ignored` leaves
    them: a student's cell equal to one of them either way is not the student's own (what it
    could differ in is not compared; the public checks' data, in strings, can differ in a last
    digit between machines)."""
    nb = cells.read(Path(source) / f"{notebook}.ipynb")
    texts = [python_lines(c.source).strip() for c in nb.cells if c.cell_type == "code" and c.source.strip()]
    return frozenset(texts), frozenset(strip_ignored(t).strip() for t in texts)


def python_lines(text: str) -> str:
    r"""``text`` with its lines ended as Python ends them, by ``\n``, ``\r\n`` or ``\r``, each
    made ``\n``; no other character ends a line (``str.splitlines`` also ends one at ``\x1c`` or
    ``\u2028``, which a comment may hold).

    Examples
    --------
    >>> python_lines("a = 1  # \x1c\u2028\r\nb = 2\rc = 3").split("\n")
    ['a = 1  # \x1c\u2028', 'b = 2', 'c = 3']
    """
    return text.replace("\r\n", "\n").replace("\r", "\n")


@lru_cache(maxsize=None)
def boilerplate(notebook: str, source: Path = NOTEBOOKS_DIR) -> str:
    """The released notebook's code (given helpers, answer stubs with their docstrings, try and
    figure cells), whose fingerprints are not counted as shared when two documents have them."""
    nb = cells.read(Path(source) / f"{notebook}.ipynb")
    return "\n\n".join(c.source for c in nb.cells if c.cell_type == "code" and cells.role(c) != "checks")


def student_code(nb, exercise: Exercise, owner: Owner, options: SimilarityOptions = SimilarityOptions(),
                 source: Path = NOTEBOOKS_DIR) -> StudentCode:
    """The student's own code in ``nb`` (a notebook read by ``submissions.load``).

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
    ...     "def skew(w):\\n    return np.cross(w, -np.eye(3))\\n\\nprint(skew([1, 2, 3]))")])
    >>> code = student_code(nb, EXERCISES["01_rigid_motion"], Owner("ada", "01.ipynb"))
    >>> print(code.functions["skew"])
    def skew(w):
        return np.cross(w, -np.eye(3))
    >>> code.whole.splitlines()[-1]
    'print(skew([1, 2, 3]))'
    """
    tasks = {t.name for t in exercise.tasks}
    exact, stripped = released_cells(exercise.name, source)
    functions: dict[str, list[str]] = {}
    whole: list[str] = []
    bare: list[str] = []
    for cell in nb.get("cells", []):
        text = _code_of(cell)
        if text is None or text.strip() in exact:
            continue
        left = strip_ignored(text)
        if left.strip() in stripped:
            continue
        whole.append(text)
        bare.append(left)
        for task, code in _definitions(text, tasks, _metadata_function(cell, tasks)):
            functions.setdefault(task, []).append(code)
    code = StudentCode(owner, exercise.name, {t: "\n\n".join(c) for t, c in functions.items()}, "\n\n".join(whole))
    if _may_reach_a_limit(bare, options):
        code.left_out = _left_out(code, options)
    return code


def _code_of(cell) -> str | None:
    """A code cell's source as text, its lines ended by ``\\n``; ``None`` for any other cell and
    for a blank one."""
    if not isinstance(cell, dict) or cell.get("cell_type") != "code":
        return None
    text = cell.get("source", "")
    if isinstance(text, list) and all(isinstance(part, str) for part in text):
        text = "".join(text)
    if not isinstance(text, str) or not text.strip():
        return None
    return python_lines(clean(text))


def _may_reach_a_limit(bare: list[str], options: SimilarityOptions) -> bool:
    """Whether the limits may leave anything out, by what :func:`strip_ignored` left of each cell:
    a document's code is never longer than that, nor is a line of it."""
    return (sum(map(len, bare)) > options.max_code_chars
            or any(len(line) > options.max_line_chars for text in bare for line in text.split("\n")))


def _left_out(code: StudentCode, options: SimilarityOptions) -> list[str]:
    """What the limits leave out of the student's documents, in words."""
    limits = {"max_line_chars": options.max_line_chars, "max_code_chars": options.max_code_chars}
    read = [normalise(text, **limits) for text in [code.whole, *code.functions.values()]]
    long_lines = max(read[0].long_lines, sum(doc.long_lines for doc in read[1:]))
    said = []
    if long_lines:
        said.append(f"{long_lines} line(s) longer than {options.max_line_chars} characters of code")
    if any(doc.cut for doc in read):
        said.append(f"code past a document's first {options.max_code_chars} characters of code")
    return said


def _metadata_function(cell: dict, tasks: set[str]) -> str | None:
    meta = cell.get("metadata", {})
    jac = meta.get("jacobian", {}) if isinstance(meta, dict) else {}
    name = jac.get("function") if isinstance(jac, dict) else None
    return name if isinstance(name, str) and name in tasks else None


def _definitions(text: str, tasks: set[str], fallback: str | None) -> list[tuple[str, str]]:
    """The top-level ``def`` of each graded function in a cell's ``text``, with its decorators.

    ``text``'s lines end at ``\\n`` only (:func:`python_lines`), as Python's line numbers count
    them. IPython's own lines (``%magic``, ``!shell``) are blanked for parsing. A cell that does
    not parse is the function its metadata names, if any, as a whole.
    """
    lines = text.split("\n")
    parseable = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in lines)
    try:
        tree = ast.parse(parseable)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return [(fallback, text)] if fallback else []
    found = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name in tasks:
            first = min([node.lineno, *(d.lineno for d in node.decorator_list)]) - 1
            found.append((node.name, "\n".join(lines[first:node.end_lineno])))
    return found


@dataclass(frozen=True)
class ReferenceCode:
    """The reference's code for one notebook, as documents: per graded function, its source in
    ``reference/`` and its ``jgrade solve`` answer cell; for the notebook, the reference modules'
    files and all the solve notebook's answer cells."""

    notebook: str
    functions: dict[str, dict[Owner, str]]
    whole: dict[Owner, str]


@lru_cache(maxsize=None)
def reference_code(notebook: str) -> ReferenceCode:
    """The reference's documents for ``notebook``.

    Examples
    --------
    >>> ref = reference_code("01_rigid_motion")
    >>> sorted(o.label for o in ref.functions["skew"])
    ['jgrade solve', 'reference/rigid_motion.py']
    """
    exercise = EXERCISES[notebook]
    defined = set(solve.GIVEN)
    functions: dict[str, dict[Owner, str]] = {}
    solved: list[str] = []
    modules: dict[str, str] = {}
    for task in exercise.tasks:
        func = getattr(reference, task.name)
        module = Path(inspect.getsourcefile(func)).resolve()
        where = module.relative_to(ROOT).as_posix()
        modules.setdefault(where, module.read_text(encoding="utf-8"))
        defined.add(task.name)
        answer = solve.solution_source(task.name, defined)
        solved.append(answer)
        functions[task.name] = {
            Owner("reference", where, is_reference=True): textwrap.dedent(inspect.getsource(func)),
            Owner("reference", SOLVE, is_reference=True): answer,
        }
    whole = {Owner("reference", where, is_reference=True): text for where, text in modules.items()}
    whole[Owner("reference", SOLVE, is_reference=True)] = "\n\n".join(solved)
    return ReferenceCode(notebook, functions, whole)
