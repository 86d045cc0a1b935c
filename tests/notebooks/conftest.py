"""Fixtures that build the student bundle and the solutions once, and execute them once."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from grader import cells, release, solve


def execute(path: Path):
    """Execute a notebook in a fresh kernel, in its own folder; return the executed notebook."""
    nb = nbformat.read(str(path), as_version=4)
    os.environ.setdefault("MPLBACKEND", "agg")
    NotebookClient(nb, timeout=180, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    return nb


@pytest.fixture(scope="session")
def bundle(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("student")
    release.main(out=out)
    return out


@pytest.fixture(scope="session")
def solutions(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("solved")
    solve.main(out=out)
    return out


@pytest.fixture(scope="session")
def executed_released(bundle):
    return {p.stem: execute(p) for p in sorted(bundle.glob("*.ipynb"))}


@pytest.fixture(scope="session")
def executed_solved(solutions):
    return {p.stem: execute(p) for p in sorted(solutions.glob("*.ipynb"))}


def text_of(cell) -> str:
    return "".join(o.get("text", "") for o in cell.get("outputs", []) if o.get("output_type") == "stream")


def errors_of(nb) -> list[str]:
    found = []
    for k, cell in enumerate(nb.cells):
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                found.append(f"cell {k} ({cells.role(cell)}): {o.get('ename')}: {o.get('evalue')}")
    return found
