"""Our own values as tagged JSON, for data the course ships (the public checks' cases).

This direction is trusted: the data is ours. Values coming *back* from a student's kernel are
decoded by the grader's whitelist decoder instead, never by ``sympify``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp


def encode(value: Any) -> Any:
    """``value`` as JSON-able data: arrays, tuples and SymPy objects tagged with ``_type``."""
    if isinstance(value, np.ndarray):
        data = [x if np.isfinite(x) else repr(x) for x in np.asarray(value, float).ravel().tolist()]
        return {"_type": "ndarray", "shape": list(value.shape), "data": data}
    if isinstance(value, (sp.Basic, sp.MatrixBase)):
        return {"_type": "sympy", "srepr": sp.srepr(value)}
    if isinstance(value, tuple):
        return {"_type": "tuple", "items": [encode(v) for v in value]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        return {str(k): encode(v) for k, v in value.items()}
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.floating, np.integer)):
        return encode(value.item())
    if isinstance(value, float) and not np.isfinite(value):
        return {"_type": "float", "value": repr(value)}  # JSON cannot spell NaN or infinity
    return value
