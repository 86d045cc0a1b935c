"""Broken input: each bad file is a clear error for that submission, and the rest is graded."""

from __future__ import annotations

import json

import nbformat
import pytest

from grader.course import cells, solve
from grader.options import Options
from grader.pipeline import grade_notebook

SECRET = b"k" * 32


def error_of(path, **options):
    r = grade_notebook(path, "s", SECRET, Options(**options))
    assert r.score == 0 and r.tasks == []
    return r.error


def test_empty_file(tmp_path):
    p = tmp_path / "03_explicit_jacobian.ipynb"
    p.write_bytes(b"")
    assert "empty" in error_of(p)


def test_binary_file(tmp_path):
    p = tmp_path / "03_explicit_jacobian.ipynb"
    p.write_bytes(bytes(range(256)) * 10)
    assert "not UTF-8" in error_of(p)


def test_invalid_json_keeps_the_notebooks_max_score(tmp_path):
    p = tmp_path / "05_representations.ipynb"
    p.write_text('{"cells": [')
    r = grade_notebook(p, "s", SECRET, Options())
    assert "not a readable notebook" in r.error and r.max_score == 5.0 and r.notebook == "05_representations"


def test_json_that_is_not_a_notebook(tmp_path):
    p = tmp_path / "01_rigid_motion.ipynb"
    p.write_text(json.dumps({"hello": "world"}))
    assert "not a readable notebook" in error_of(p) or "not a notebook" in error_of(p)


def test_unrecognised_notebook(tmp_path):
    p = tmp_path / "holiday_photos.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), str(p))
    assert "not one of the course's notebooks" in error_of(p)


def test_over_the_size_limit_is_refused(tmp_path):
    p = tmp_path / "01_rigid_motion.ipynb"
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("x" * 100_000)]
    nbformat.write(nb, str(p))
    assert "over the limit" in error_of(p, max_notebook_bytes=50_000)


@pytest.mark.kernel
def test_nbformat_3_is_upgraded_and_graded(tmp_path):
    solve.main(out=tmp_path / "solved")
    nb = cells.read(tmp_path / "solved" / "01_rigid_motion.ipynb")
    old = nbformat.convert(nb, 3)
    p = tmp_path / "01_rigid_motion.ipynb"
    p.write_text(nbformat.writes(old, version=3))
    assert json.loads(p.read_text())["nbformat"] == 3
    r = grade_notebook(p, "s", SECRET, Options())
    assert r.error is None and r.score == r.max_score


@pytest.mark.kernel
def test_ten_thousand_cells_within_the_limit_are_graded(tmp_path):
    solve.main(out=tmp_path / "solved")
    nb = cells.read(tmp_path / "solved" / "01_rigid_motion.ipynb")
    nb.cells[1:1] = [nbformat.v4.new_markdown_cell(f"note {k}") for k in range(10_000)]
    p = tmp_path / "01_rigid_motion.ipynb"
    nbformat.write(nb, str(p))
    r = grade_notebook(p, "s", SECRET, Options())
    assert r.error is None and r.score == r.max_score
