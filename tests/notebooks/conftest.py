"""Fixtures that build the student bundle and the solutions once."""

from __future__ import annotations

from pathlib import Path

import pytest

from grader.course import release, solve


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
