"""What an exercise is: a notebook's tasks, each with its cases, its comparison and its mistakes.

A task is a declaration: its reference function (whose name is the curriculum function's), its
points, how to draw its hidden cases from a seeded generator, its fixed public cases, how an
answer is compared, and the known-wrong answers of its common mistakes. How cases are drawn
lives in ``cases.py`` and ``families.py``; how answers are compared in ``checks/``.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

Status = Literal["passed", "wrong", "raised", "missing", "timeout", "kernel_died", "bad_output"]
STATUSES: tuple[str, ...] = ("passed", "wrong", "raised", "missing", "timeout", "kernel_died", "bad_output")

#: Hidden cases per task unless the task says otherwise.
DEFAULT_K = 20
#: Arguments in radians: a numeric task with one gets the known mistake of converting it again.
ANGLE_ARGUMENTS = ("q",)


@dataclass(frozen=True)
class Case:
    """One call of a graded function: its arguments, and what a reader needs to know about it.

    ``args`` and ``kwargs`` are what the student's function receives (lists, tuples, numbers,
    strings, NumPy arrays, SymPy objects). ``label`` names the case for feedback ("planar 2R at
    q = 0"); ``shown`` holds the inputs as a student should see them (the robot, q).
    """

    label: str
    args: tuple[Any, ...]
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    shown: Mapping[str, Any] = field(default_factory=dict)
    tags: tuple[str, ...] = ()
    #: What the grader needs to build the expected value beyond the arguments (never sent to
    #: the kernel), e.g. a family's singular configurations.
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Mistake:
    """A known-wrong answer: a function with the task's signature that makes one common mistake.

    ``name`` is what a student is told the mistake is, ``hint`` how to put it right. A name is
    given for a task as a whole: only when the answer equals this mistake's value on every case
    it fails, is right on every case where this mistake is right too, and no other known mistake
    fits as well (``checks.name_mistake``). Two mistakes with the same values on every case can
    then never be named, so each must differ from every other on some case.

    ``wrong`` returns one value, or, where the mistake has several and the machine picks one (any
    vector of a null space, either sign; a number rounding puts on either side of 0), the set of
    them (``checks.UnitVectors``, ``checks.NumbersBetween``, ``checks.AnyOf``): never one value
    that another machine's BLAS would not return.
    """

    name: str
    hint: str
    wrong: Callable[..., Any]
    #: The mistake as a student writes it, where ``wrong`` gives a set: it returns the one value
    #: this machine's libraries pick, which must be in the set (``None``: ``wrong`` is that already).
    written: Callable[..., Any] | None = None

    @property
    def answer(self) -> Callable[..., Any]:
        """The mistake as an answer a student hands in: ``written``, else ``wrong``."""
        return self.written or self.wrong


def _with_scaled_argument(reference, k, factor, *args, **kwargs):
    """``reference`` called with its ``k``-th argument multiplied by ``factor``."""
    args = list(args)
    if k < len(args):
        args[k] = (np.asarray(args[k], dtype=float) * factor).tolist()
    return reference(*args, **kwargs)


@dataclass(frozen=True, kw_only=True)
class Task:
    """One graded function of a notebook, named by its reference function.

    ``reference`` is the function of ``reference/`` that defines the right answer; its name is
    the task's name, the curriculum function the student writes (``skew``). ``hidden(rng, k)``
    draws ``k`` hidden cases, ``public()`` gives the fixed public cases of the check cell.

    Examples
    --------
    >>> import reference as ref
    >>> t = Task(reference=ref.skew, points=1, hidden=lambda rng, k: [],
    ...          public=lambda: [Case("w = x", ([1.0, 0.0, 0.0],))])
    >>> t.name, t.expected(t.public()[0])[2].tolist()
    ('skew', [0.0, 1.0, 0.0])
    """

    points: float
    reference: Callable[..., Any]
    hidden: Callable[[np.random.Generator, int], list[Case]]
    public: Callable[[], list[Case]]
    compare: str = "allclose"
    compare_options: Mapping[str, Any] = field(default_factory=dict)
    mistakes: tuple[Mistake, ...] = ()
    k: int = DEFAULT_K
    #: For comparisons that need more than the reference's return value (``zero_sets``):
    #: builds the expected value from the case. ``None`` means ``reference(*args, **kwargs)``.
    expect: Callable[[Case], Any] | None = None

    @property
    def name(self) -> str:
        """The graded function's name: its reference function's (``"basic_jacobian"``)."""
        return self.reference.__name__

    def expected(self, case: Case) -> Any:
        """The correct answer for ``case``, from the reference."""
        if self.expect is not None:
            return self.expect(case)
        return self.reference(*case.args, **dict(case.kwargs))

    @functools.cached_property
    def derived_mistakes(self) -> tuple[Mistake, ...]:
        """Known mistakes every task of its kind has, built from the reference: an argument in
        radians (``ANGLE_ARGUMENTS``) converted to radians once more."""
        if self.compare != "allclose":
            return ()
        try:
            names = list(inspect.signature(self.reference).parameters)
        except (TypeError, ValueError):
            return ()
        declared = {m.name for m in self.mistakes}
        out = []
        for k, n in enumerate(names):
            name = f"{n} converted to radians"
            if n in ANGLE_ARGUMENTS and name not in declared:
                out.append(Mistake(name, f"{n} is in radians already: converting it again (np.radians, "
                                   "np.deg2rad) makes every joint value 57 times too small",
                                   functools.partial(_with_scaled_argument, self.reference, k, math.pi / 180)))
        return tuple(out)

    def known_wrong(self, case: Case, expected: Any) -> list[tuple[Mistake, Any]]:
        """Each known mistake's value on ``case`` (the declared ones, then ``derived_mistakes``),
        where it runs and differs from ``expected`` (a set of values: where one of them does).

        A mistake that gives the right answer on a case cannot be named from that case.
        """
        from .checks import mistake_can_fail

        out = []
        for m in (*self.mistakes, *self.derived_mistakes):
            try:
                value = m.wrong(*case.args, **dict(case.kwargs))
            except Exception:  # noqa: BLE001 - a mistake that cannot run on this case names nothing here
                continue
            if mistake_can_fail(self.compare, expected, value, **self.compare_options):
                out.append((m, value))
        return out


@dataclass(frozen=True)
class Exercise:
    """One notebook: its canonical name (``"03_explicit_jacobian"``), title and tasks in order."""

    name: str
    title: str
    tasks: tuple[Task, ...]

    def task(self, name: str) -> Task:
        for t in self.tasks:
            if t.name == name:
                return t
        raise KeyError(f"{self.name} has no task {name!r}")

    @property
    def max_score(self) -> float:
        return float(sum(t.points for t in self.tasks))
