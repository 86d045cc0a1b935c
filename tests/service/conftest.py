"""The fixture of the service's tests; the bench itself is ``servicebench.py``."""

from __future__ import annotations

import pytest

from servicebench import Bench, new_bench


@pytest.fixture()
def bench(tmp_path) -> Bench:
    return new_bench(tmp_path / "course")
