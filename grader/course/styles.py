"""Right answers written in several styles, as different students would write them.

``samples/answer_styles/<notebook>.py`` holds, for every task of that notebook, at least four right
answers that do not share the reference's approach or each other's: a loop where the reference
is vectorised, a skew matrix where it uses ``np.cross``, SymPy's own method where it loops, and
so on. Each is a top-level function named ``<task>__<style>`` (``skew__by_cross``), written as a
student's answer cell: it may use ``np`` and ``sp`` (the notebook's setup cell), the given
helpers (``dh_transform``, ``fk_all``) and the notebook's other graded functions by their names.

They serve the demo's and the benchmark's synthetic students, and the tests that an honest
style passes the checks and is not taken for a copy. The files are read, never imported: a
style's source is its ``def`` with the function renamed to the task.
"""

from __future__ import annotations

import ast
from pathlib import Path

from grader.layout import SAMPLES_DIR

FOLDER = SAMPLES_DIR / "answer_styles"


def answer_styles(folder: Path = FOLDER) -> dict[str, dict[str, dict[str, str]]]:
    """``{notebook: {task: {style: source}}}`` from the files in ``folder``, in file order.

    Examples
    --------
    >>> styles = answer_styles()
    >>> source = styles["01_rigid_motion"]["skew"]["by_cross"]
    >>> source.splitlines()[0]
    'def skew(w):'
    """
    found: dict[str, dict[str, dict[str, str]]] = {}
    for path in sorted(Path(folder).glob("[0-9][0-9]_*.py")):
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        tasks: dict[str, dict[str, str]] = {}
        for node in ast.parse(text, filename=str(path)).body:
            if not isinstance(node, ast.FunctionDef) or "__" not in node.name.strip("_"):
                continue
            task, _, style = node.name.partition("__")
            first = (node.decorator_list[0].lineno if node.decorator_list else node.lineno) - 1
            source = "".join(lines[first:node.end_lineno])
            tasks.setdefault(task, {})[style] = source.replace(f"def {node.name}(", f"def {task}(", 1)
        found[path.stem] = tasks
    return found
