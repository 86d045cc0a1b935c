"""Every exercise of the course, by canonical notebook name, in order."""

from __future__ import annotations

from . import (
    explicit_jacobian,
    jacobian_frames,
    representations,
    rigid_motion,
    singularities,
    velocity_propagation,
)
from .spec import Exercise

EXERCISES: dict[str, Exercise] = {
    m.EXERCISE.name: m.EXERCISE
    for m in (rigid_motion, velocity_propagation, explicit_jacobian, jacobian_frames, representations, singularities)
}


def exercise(name: str) -> Exercise:
    """The exercise called ``name`` (``"03_explicit_jacobian"``)."""
    try:
        return EXERCISES[name]
    except KeyError:
        raise KeyError(f"no exercise {name!r}; the course has {', '.join(EXERCISES)}") from None
