"""What keeps ``jgrade similarity`` quick on a class, each held to what it replaces.

* the command imports neither SymPy, nbformat (and jsonschema), the reference nor the exercises'
  catalogue: the names it needs are ``exercises.names``, which says what the catalogue says;
* the reference's documents read from ``reference/``'s files (none run) are those of the
  imported reference and ``jgrade solve``, to the character;
* ``submissions.load_cells`` reads what ``submissions.load`` reads of every course notebook and
  sample, and refuses every file ``load`` refuses, with the same message;
* the released notebooks read as JSON are what nbformat reads of them.

Nothing here starts a kernel; one test starts a Python process (the imports).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from exercises.catalog import EXERCISES
from exercises.names import NOTEBOOKS, TITLES
from grader import submissions
from grader.course import cells
from grader.layout import NOTEBOOKS_DIR, ROOT
from grader.options import Options
from grader.similarity.code import released_notebook
from grader.similarity.reference import Unsure, imported_reference, read_reference

HEAVY = ("sympy", "nbformat", "jsonschema", "reference", "exercises.catalog", "grader.outputs.gradebook",
         "grader.course.cells", "pygments.lexers", "tqdm")


def test_the_similarity_command_imports_nothing_it_does_not_need():
    code = ("import sys; from grader import cli; from grader.similarity import command; "
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    found = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert found.stdout.strip() == "[]", found.stdout


def test_the_names_are_the_catalogues():
    assert NOTEBOOKS == {name: tuple(t.name for t in e.tasks) for name, e in EXERCISES.items()}, \
        "a notebook or task of exercises/catalog.py is missing from exercises/names.py (or the other way)"
    assert TITLES == {name: e.title for name, e in EXERCISES.items()}


@pytest.mark.parametrize("notebook", list(NOTEBOOKS))
def test_the_reference_read_from_its_files_is_the_imported_one(notebook):
    try:
        found = read_reference(notebook)
    except Unsure as exc:  # the command then imports the reference: correct, only slower
        pytest.fail(f"the reference's files of {notebook} could not be read without running them: {exc}")
    assert found == imported_reference(notebook)


def test_the_given_names_are_jgrade_solves():
    from grader.course import solve
    from grader.similarity import reference

    assert reference.GIVEN == solve.GIVEN


def test_a_reference_the_files_cannot_tell_is_unsure(tmp_path):
    package = tmp_path / "reference"
    package.mkdir()
    (package / "__init__.py").write_text("from .m import skew\n", encoding="utf-8")
    (package / "m.py").write_text("import numpy as np\nSCALE = 2 * np.pi\n\ndef skew(w):\n    return SCALE * w\n",
                                  encoding="utf-8")
    with pytest.raises(Unsure):
        read_reference("01_rigid_motion", package)


def test_the_released_notebooks_read_as_json_are_nbformats():
    for name in NOTEBOOKS:
        nb = cells.read(NOTEBOOKS_DIR / f"{name}.ipynb")
        assert released_notebook(name) == tuple((c.cell_type, cells.role(c), c.source) for c in nb.cells)


def _outcome(read, path: Path, options: Options = Options()):
    """What ``jgrade similarity`` reads of a file: its refusal, or each cell's type, source and
    ``jacobian`` metadata, and the notebook's (nbformat adds cell ids and drops transient keys:
    neither is read)."""
    try:
        nb = read(path, options)
    except submissions.SubmissionError as exc:
        return ("refused", str(exc))
    meta = nb.get("metadata", {})
    return ("read", [(c.get("cell_type"), c.get("source"), c.get("metadata", {}).get("jacobian"))
                     for c in nb.get("cells")], meta.get("jacobian") if isinstance(meta, dict) else meta)


def _notebook(**changes) -> dict:
    nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {"jacobian": {"exercise": "01_rigid_motion"}},
          "cells": [{"cell_type": "code", "id": "a", "metadata": {"jacobian": {"function": "skew"}},
                     "source": ["def skew(w):\n", "    return w\n"], "outputs": [], "execution_count": None},
                    {"cell_type": "markdown", "id": "b", "metadata": {}, "source": "# x"}]}
    nb.update(changes)
    return nb


def _cell(**changes) -> dict:
    return _notebook(cells=[{**_notebook()["cells"][0], **changes}])


def _deep(depth: int):
    value: list = []
    for _ in range(depth):
        value = [value]
    return value


HOSTILE = {
    "plain": _notebook(),
    "not json": "{ this is not json",
    "a list": [1, 2, 3],
    "format 3": {**_notebook(), "nbformat": 3},
    "format 5": {**_notebook(), "nbformat": 5},
    "format as text": {**_notebook(), "nbformat": "4"},
    "minor as text": _notebook(nbformat_minor="x"),
    "minor unknown": _notebook(nbformat_minor=99),
    "no minor": {k: v for k, v in _notebook().items() if k != "nbformat_minor"},
    "no metadata": {k: v for k, v in _notebook().items() if k != "metadata"},
    "metadata a list": _notebook(metadata=[1]),
    "no cells": {k: v for k, v in _notebook().items() if k != "cells"},
    "cells an object": _notebook(cells={"a": 1}),
    "a cell as text": _notebook(cells=["x = 1"]),
    "a cell without metadata": _notebook(cells=[{"cell_type": "code", "source": "x", "outputs": []}]),
    "cell metadata a list": _cell(metadata=[1]),
    "source with a number": _cell(source=["x = 1\n", 2]),
    "source a number": _cell(source=5),
    "id a list": _cell(id=[1]),
    "ids the same": _notebook(cells=[_notebook()["cells"][0], _notebook()["cells"][0]]),
    "no ids": _notebook(cells=[{k: v for k, v in c.items() if k != "id"} for c in _notebook()["cells"]]),
    "outputs an object": _cell(outputs={"a": 1}),
    "an output as text": _cell(outputs=["x"]),
    "output type a list": _cell(outputs=[{"output_type": ["x"]}]),
    "stream text with a number": _cell(outputs=[{"output_type": "stream", "name": "stdout", "text": ["a", 1]}]),
    "display data a list": _cell(outputs=[{"output_type": "display_data", "data": [1], "metadata": {}}]),
    "attachments a list": _cell(attachments=[1]),
    "nested 40 deep": _notebook(metadata={"deep": _deep(40)}),
    "nested 600 deep": _notebook(metadata={"deep": _deep(600)}),
    "nested 5000 deep": json.dumps(_notebook(metadata={"deep": "here"})).replace('"here"', "[" * 5000 + "]" * 5000),
    "a lone surrogate": _cell(source="x = '\ud800'\n"),
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_load_cells_reads_and_refuses_what_load_does(tmp_path, case):
    path = tmp_path / "01_rigid_motion.ipynb"
    value = HOSTILE[case]
    text = value if isinstance(value, str) else json.dumps(value)
    path.write_text(text, encoding="utf-8")
    assert _outcome(submissions.load_cells, path) == _outcome(submissions.load, path)


def test_load_cells_refuses_the_files_load_refuses(tmp_path):
    big = tmp_path / "big.ipynb"
    big.write_text(json.dumps(_notebook(metadata={"x": "y" * 200})), encoding="utf-8")
    link = tmp_path / "link.ipynb"
    os.symlink(big, link)
    fifo = tmp_path / "fifo.ipynb"
    os.mkfifo(fifo)
    (tmp_path / "empty.ipynb").write_bytes(b"  \n")
    (tmp_path / "latin.ipynb").write_bytes('{"x": "é"}'.encode("latin-1"))
    (tmp_path / "bom.ipynb").write_bytes(b"\xef\xbb\xbf" + json.dumps(_notebook()).encode())
    (tmp_path / "folder.ipynb").mkdir()
    for name in ("link.ipynb", "fifo.ipynb", "empty.ipynb", "latin.ipynb", "bom.ipynb", "folder.ipynb"):
        found = _outcome(submissions.load_cells, tmp_path / name)
        assert found == _outcome(submissions.load, tmp_path / name), name
        assert found[0] == ("read" if name == "bom.ipynb" else "refused"), name
    small = replace(Options(), max_notebook_bytes=100)
    found = _outcome(submissions.load_cells, big, small)
    assert found == _outcome(submissions.load, big, small) and "over the limit" in found[1]


def test_load_cells_reads_every_sample_as_load_does():
    paths = sorted(NOTEBOOKS_DIR.glob("*.ipynb")) + sorted((ROOT / "samples").rglob("*.ipynb"))
    assert len(paths) >= 6
    for path in paths:
        assert _outcome(submissions.load_cells, path) == _outcome(submissions.load, path), path
