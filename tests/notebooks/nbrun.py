"""Running notebooks for the tests: execute one, read its outputs and errors."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from grader.course import cells


def execute(path: Path):
    """Execute a notebook in a fresh kernel, in its own folder; return the executed notebook."""
    nb = nbformat.read(str(path), as_version=4)
    os.environ.setdefault("MPLBACKEND", "agg")
    NotebookClient(nb, timeout=180, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    return nb


def text_of(cell) -> str:
    return "".join(o.get("text", "") for o in cell.get("outputs", []) if o.get("output_type") == "stream")


def errors_of(nb) -> list[str]:
    found = []
    for k, cell in enumerate(nb.cells):
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                found.append(f"cell {k} ({cells.role(cell)}): {o.get('ename')}: {o.get('evalue')}")
    return found
