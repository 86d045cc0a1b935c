"""``jgrade release``: the student bundle — the notebooks with fresh given and check cells, and a README."""

from __future__ import annotations

from pathlib import Path

from grader.course import cells

STUDENT_README = """\
# Jacobians: the notebooks

Six notebooks, one concept each, in order:

{listing}

Each notebook explains a piece of the theory, then asks you to write a function. After each
answer cell comes a check cell: run it to try your function on a few public cases. It tells
you which case failed, what was expected, what came back, and — when it recognises a common
mistake — what that mistake is. Your instructor's grader tries many more cases, on robots of
its own, so a passing public check is a good sign, not a guarantee.

## Opening the notebooks

With Python 3.11 or newer, from this folder:

```sh
python3 -m venv .venv && .venv/bin/pip install jupyterlab numpy sympy matplotlib && .venv/bin/jupyter lab
```

(On Windows: `py -m venv .venv`, then `.venv\\Scripts\\pip install ...` and `.venv\\Scripts\\jupyter lab`.)

Write your answers in the cells marked `# YOUR ANSWER`. Leave the locked cells (imports, given
helpers, checks) as they are; you may add cells of your own anywhere. Hand in the `.ipynb` files.
"""


def main(*, out: Path, source: Path = cells.NOTEBOOKS_DIR) -> int:
    """Write the student bundle to ``out``: the six notebooks and a README."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    listing = []
    for path, exercise in cells.course_notebooks(source):
        nb = cells.refresh(cells.read(path), exercise)
        cells.write(nb, out / path.name)
        listing.append(f"- `{path.name}` — {exercise.title}")
    (out / "README.md").write_text(STUDENT_README.format(listing="\n".join(listing)), encoding="utf-8")
    print(f"released {len(listing)} notebooks to {out}")
    return 0


def refresh_in_place(source: Path = cells.NOTEBOOKS_DIR) -> int:
    """Refresh the committed notebooks' given and checks cells from ``exercises/`` (``make notebooks``).

    A task declared in ``exercises/`` that a notebook has no answer and check cells for gets them
    first (``cells.scaffold``): an answer cell with the reference's signature and docstring, and
    its check cell, at the end of the notebook.
    """
    for path, exercise in cells.course_notebooks(source):
        nb = cells.read(path)
        for name in cells.scaffold(nb, exercise):
            print(f"{path.name}: added the missing answer or check cell of {name}; write its text around it")
        cells.write(cells.refresh(nb, exercise), path)
    print(f"refreshed the notebooks in {source}")
    return 0
