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
import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from exercises.names import NOTEBOOKS

from grader.layout import NOTEBOOKS_DIR
from grader.options import SimilarityOptions
from grader.similarity.compare import normalise, strip_ignored
from grader.similarity.reference import SOLVE, ReferenceCode, reference_code  # noqa: F401 - this module's names too

#: What a notebook's own document is called beside its functions' (never a task's name).
WHOLE = ""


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
def released_notebook(notebook: str, source: Path = NOTEBOOKS_DIR) -> tuple[tuple[str, str | None, str], ...]:
    """The released notebook's cells as ``(cell type, role, source)`` (the course's own file, a
    notebook of format 4, read as JSON: what ``nbformat`` would read of these three)."""
    nb = json.loads((Path(source) / f"{notebook}.ipynb").read_text(encoding="utf-8"))
    found = []
    for cell in nb["cells"]:
        text = cell.get("source", "")
        meta = cell.get("metadata", {}).get("jacobian", {})
        found.append((cell.get("cell_type"), meta.get("role"), "".join(text) if isinstance(text, list) else text))
    return tuple(found)


@lru_cache(maxsize=None)
def released_cells(notebook: str, source: Path = NOTEBOOKS_DIR) -> tuple[frozenset[str], frozenset[str], frozenset[str]]:
    """The code cells of the released notebook, as they are and as :func:`strip_ignored` leaves
    them: a student's cell equal to one of them either way is not the student's own (what it
    could differ in is not compared; the public checks' data, in strings, can differ in a last
    digit between machines). Third, the cells' sources as written, which a student's cell left
    as it was is (found without reading it: the public checks' cell is most of a notebook)."""
    released = [text for kind, _, text in released_notebook(notebook, source) if kind == "code" and text.strip()]
    texts = [python_lines(t).strip() for t in released]
    return (frozenset(texts), frozenset(strip_ignored(t).strip() for t in texts),
            frozenset(t for t in released if clean(t) == t))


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
    return "\n\n".join(text for kind, role, text in released_notebook(notebook, source)
                       if kind == "code" and role != "checks")


def student_code(nb, exercise, owner: Owner, options: SimilarityOptions = SimilarityOptions(),
                 source: Path = NOTEBOOKS_DIR) -> StudentCode:
    """The student's own code in ``nb`` (a notebook read by ``submissions.load`` or
    ``submissions.load_cells``); ``exercise`` the course notebook it is (an ``Exercise``, or its name).

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
    ...     "def skew(w):\\n    return np.cross(w, -np.eye(3))\\n\\nprint(skew([1, 2, 3]))")])
    >>> code = student_code(nb, "01_rigid_motion", Owner("ada", "01.ipynb"))
    >>> print(code.functions["skew"])
    def skew(w):
        return np.cross(w, -np.eye(3))
    >>> code.whole.splitlines()[-1]
    'print(skew([1, 2, 3]))'
    """
    name = exercise if isinstance(exercise, str) else exercise.name
    tasks = set(NOTEBOOKS[name])
    exact, stripped, written = released_cells(name, source)
    functions: dict[str, list[str]] = {}
    whole: list[str] = []
    bare: list[str] = []
    for cell in nb.get("cells", []):
        if isinstance(cell, dict) and isinstance(cell.get("source"), str) and cell["source"] in written:
            continue  # a released cell as it was: _code_of would find it in `exact`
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
    code = StudentCode(owner, name, {t: "\n\n".join(c) for t, c in functions.items()}, "\n\n".join(whole))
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
