"""Shared setup for the reference correctness tests.

The independent helpers (local forward kinematics, finite differences, random robots, random
rotations) live in ``refcheck_helpers.py`` next to this file, so that the test modules can import
them as plain functions; this file only makes the imports work however pytest is started.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

_HERE = Path(__file__).resolve().parent
_REPO = _HERE.parents[1]

# The editable install in .venv may resolve ``reference`` as a namespace package (it was created
# before reference/__init__.py existed). Putting the repository first on sys.path makes
# ``import reference`` find the real package whether pytest runs as ``python -m pytest`` (which
# adds the working directory) or as the ``pytest`` script (which does not).
for path in (str(_REPO), str(_HERE)):
    if path not in sys.path:
        sys.path.insert(0, path)


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh, fixed-seed generator for each test that asks for one."""
    return np.random.default_rng(20240611)
