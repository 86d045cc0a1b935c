"""Fixtures that build the student bundle and the solutions once, and execute them once."""

from __future__ import annotations

from pathlib import Path

import pytest

from grader.course import release, solve
from nbrun import execute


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


