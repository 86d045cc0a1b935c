"""``jgrade nbgrader source``: the source notebooks from which ``nbgrader generate_assignment``
makes the student version.

Each answer cell keeps its function's signature and docstring; its body holds the reference's
answer between nbgrader's solution markers (``### BEGIN SOLUTION`` / ``### END SOLUTION``).
nbgrader replaces what is between the markers by its code stub, so with the stub set in the
course's ``nbgrader_config.py`` (``raise NotImplementedError``, written here when the course has
no config yet) the released notebook is cell for cell the one ``jgrade release`` writes. Every
notebook is an assignment of its own, named after it: ``source/01_rigid_motion/01_rigid_motion.ipynb``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from exercises.spec import Exercise

from grader.course import cells, solve

#: What nbgrader puts between an answer's signature and docstring and the next cell: the line
#: every released answer cell ends with.
CODE_STUB = "raise NotImplementedError"

#: The course's nbgrader settings that the source notebooks rely on.
CONFIG = f'''\
# nbgrader settings for the Jacobian course (written by `jgrade nbgrader source`).
c = get_config()  # noqa: F821 - nbgrader's config loader defines it

# An answer cell keeps its function's signature and docstring: only the body between the solution
# markers is replaced, by the line the course's released notebooks end each answer with.
c.ClearSolutions.code_stub = {{"python": {CODE_STUB!r}}}
'''

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"


class SourceError(ValueError):
    """A course notebook cannot be turned into an nbgrader source notebook (an answer cell that
    does not end with the stub line)."""


def source_notebook(nb, exercise: Exercise):
    """``nb`` refreshed as a release is, each answer cell's stub line replaced by the reference's
    answer between nbgrader's solution markers.

    Raises :class:`SourceError` when an answer cell does not end with ``    raise NotImplementedError``.
    """
    nb = cells.refresh(nb, exercise)
    defined = set(solve.GIVEN)
    for cell in nb.cells:
        if cells.role(cell) != "answer":
            continue
        name = cells.function_of(cell)
        lines = cell.source.rstrip().splitlines()
        if not lines or lines[-1] != f"    {CODE_STUB}":
            raise SourceError(f"{exercise.name}: the answer cell of {name} does not end with "
                              f"'    {CODE_STUB}', the line nbgrader's solution region takes the place of")
        region = solve.solution_region(name, defined | {name}).rstrip("\n")
        closing = END if "\n\n# What " in region else f"    {END}"  # after top-level helpers: at the margin
        cell.source = "\n".join([*lines[:-1], f"    {BEGIN}", region, closing])
        defined.add(name)
    return nb


def main(*, course: Path, source: Path = cells.NOTEBOOKS_DIR, stream=sys.stdout) -> int:
    """Write ``course/source/<notebook>/<notebook>.ipynb`` for the six notebooks, and
    ``course/nbgrader_config.py`` when the course has none."""
    course = Path(course)
    written = 0
    for path, exercise in cells.course_notebooks(source):
        try:
            nb = source_notebook(cells.read(path), exercise)
        except SourceError as exc:
            print(f"jgrade nbgrader source: {exc}", file=sys.stderr)
            return 2
        cells.write(nb, course / "source" / exercise.name / path.name)
        written += 1
    print(f"wrote {written} source notebooks to {course / 'source'} (one assignment per notebook)", file=stream)
    config = course / "nbgrader_config.py"
    if not config.exists():
        config.write_text(CONFIG, encoding="utf-8")
        print(f"wrote {config}: nbgrader's code stub for the answer cells", file=stream)
    elif "ClearSolutions.code_stub" not in config.read_text(encoding="utf-8", errors="replace"):
        print(f"{config} does not set nbgrader's code stub; add this line to it, so that the released answer "
              f"cells end as jgrade's do:\n    c.ClearSolutions.code_stub = {{\"python\": {CODE_STUB!r}}}", file=stream)
    return 0
