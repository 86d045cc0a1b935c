"""Values from a student's kernel, as the grader judges them: the wire format, decoded plain.

The format, its whitelist and its caps are ``exercises/wire.py`` (the very code the kernel's
harness encodes with). Here the grader's one choice: SymPy values are decoded plain, symbols
without the assumptions the student declared them with and every matrix immutable.

Examples
--------
>>> decode({"_type": "sympy", "tree": ["Symbol", "q1", {"real": True}]}).is_real is None
True
"""

from __future__ import annotations

from typing import Any

from exercises.wire import LIMITS, DecodeError, Unsupported, cheap_to_judge
from exercises.wire import decode as _decode

__all__ = ["DecodeError", "Unsupported", "cheap_to_judge", "decode"]


def decode(value: Any) -> Any:
    """Decode a JSON value from the kernel into Python, NumPy and plain SymPy values.

    Raises ``DecodeError`` for anything malformed, too large or not whitelisted.
    """
    return _decode(value, LIMITS, plain=True)
