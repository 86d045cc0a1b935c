"""Reading executed notebooks in the tests: their printed text and their errors."""

from __future__ import annotations

from grader.course import cells


def text_of(cell) -> str:
    return "".join(o.get("text", "") for o in cell.get("outputs", []) if o.get("output_type") == "stream")


def errors_of(nb) -> list[str]:
    found = []
    for k, cell in enumerate(nb.cells):
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                found.append(f"cell {k} ({cells.role(cell)}): {o.get('ename')}: {o.get('evalue')}")
    return found
