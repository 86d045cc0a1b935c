# Public checks: run a few fixed cases on your function and say what is right and what is not.
# The expected values were computed when this notebook was released; nothing here needs the
# course's reference implementation. A check that finds a problem prints its report, then raises
# PublicCheckFailed: the cell fails, as any test cell of an nbgrader course fails (its Validate
# button and its autograder count such a cell as failed), and "Run All" stops there.
import copy as _copy
import inspect as _inspect
import json as _json
import signal as _signal
import threading as _threading

#: A check stops after this many seconds (all its cases together).
CHECK_SECONDS = 10.0
#: What the grader allows each call of a hidden case, for the message of a check that stops.
GRADER_CALL_SECONDS = 10.0


# ``_wire``, the wire module (exercises/wire.py), is put into this namespace before this code runs:
# by the checks cell (``grader.course.cells.checks_source``), which runs the module's own source.


def _decode(value):
    """Turn the stored JSON back into Python values (arrays, tuples, SymPy objects), as the
    grader's harness does with the arguments it passes."""
    return _wire.decode(value)


class _TooLong(BaseException):
    """Raised by the alarm inside a check that runs too long (a BaseException, so that an
    ``except Exception`` in the checked function does not swallow it)."""


class _TimeLimit:
    """At most ``seconds`` for the block, by ``SIGALRM``, where that is possible: in the main
    thread (a notebook's code runs there), on a system with ``setitimer``, and when no other
    timer is running. Elsewhere the block runs without a limit. The previous handler is put back."""

    def __init__(self, seconds):
        self.seconds, self.armed, self.old = seconds, False, None

    def __enter__(self):
        usable = hasattr(_signal, "setitimer") and hasattr(_signal, "SIGALRM") and \
            _threading.current_thread() is _threading.main_thread()
        if not usable or not self.seconds:
            return self
        try:
            if _signal.getitimer(_signal.ITIMER_REAL)[0] > 0:
                return self  # someone else's timer: leave it alone
            self.old = _signal.signal(_signal.SIGALRM, _ring)
            _signal.setitimer(_signal.ITIMER_REAL, self.seconds)
            self.armed = True
        except (ValueError, OSError):
            pass
        return self

    def __exit__(self, *exc):
        if self.armed:
            _signal.setitimer(_signal.ITIMER_REAL, 0)
            _signal.signal(_signal.SIGALRM, self.old if self.old is not None else _signal.SIG_DFL)
        return False


def _ring(signum, frame):
    raise _TooLong()


class PublicCheckFailed(AssertionError):
    """A public check did not pass: its report, printed just above, says why."""


def check(name, func):
    """Run the public cases of ``name`` on ``func``, print a short report, and raise
    ``PublicCheckFailed`` unless every case passed.

    The first line starts with ``✓`` when every case passes, else with ``✗ name:``. When the
    answer is wrong on the cases in one recognisable way (a known mistake, a transposed matrix,
    ...), the report names it; it names nothing when unsure."""
    try:
        report = _report(name, func)
    except Exception as exc:  # noqa: BLE001 - the check's own failure is reported like a failed case
        report = f"✗ {name}: the check itself failed ({type(exc).__name__}: {_one_line(exc, 200)})"
    print(report)
    if not report.startswith("✓"):
        raise PublicCheckFailed(report.splitlines()[0].removeprefix("✗ ")) from None


def _report(name, func):
    """The report of ``check`` as text (several lines)."""
    spec = _PUBLIC.get(name)
    if spec is None:
        return f"✗ {name}: no public cases for this function"
    if not callable(func):
        return f"✗ {name}: expected a function, got {_one_line(type(func).__name__, 40)}"
    cases = spec["cases"]
    runs, stop = _run_all(name, func, spec)
    if stop:
        return stop
    failed = [k for k, r in enumerate(runs) if r["status"] != "passed"]
    if not failed:
        return f"✓ {name}: all {len(cases)} public cases pass. (The grader will try many more.)"
    first = runs[failed[0]]
    k, label = failed[0] + 1, first["case"]["label"]
    lines = []
    if first["status"] == "raised":
        lines.append(f"✗ {name}: case {k} of {len(cases)} ({label}) raised {first['message']}")
    elif first["status"] == "changed":
        lines.append(f"✗ {name}: case {k} of {len(cases)} failed: {label}")
        lines.append(f"    {first['message']}")
    else:
        lines.append(f"✗ {name}: case {k} of {len(cases)} failed: {label}")
        lines.append(f"    {first['message']}")
        expected, got = first["expected"], first["got"]
        d = _digits_for(expected, got)
        lines.append(f"    expected: {_show(expected, d)}")
        lines.append(f"    got:      {_show(got, d)}")
    if len(failed) > 1:
        lines.append(f"    ({len(failed)} of {len(cases)} public cases fail.)")
    named = _name(spec, func, runs)
    if named:
        lines.append("    " + named)
    else:  # no name for every case; the first case that raised may still say why it did
        j = next((j for j in failed if runs[j]["status"] == "raised"), None)
        said = explain_raised(runs[j]["message"], runs[j]["args"], _parameters(func)) if j is not None else None
        if said and j == failed[0]:
            lines.append(f"    Why it raised: {said[1]}.")
        elif said:
            lines.append(f"    Case {j + 1} ({runs[j]['case']['label']}) raised {runs[j]['message']}")
            lines.append(f"    Why it raised: {said[1]}.")
    return "\n".join(lines)


def _run_all(name, func, spec):
    """Every public case of ``spec`` run on ``func``: ``(runs, None)``, or ``(runs, report)`` when
    the check must stop (not implemented yet, too long)."""
    cases = spec["cases"]
    runs = []
    with _TimeLimit(CHECK_SECONDS):
        try:
            for case in cases:
                runs.append({"case": case, "status": "running"})
                stop = _run(name, func, spec, runs[-1])
                if stop:
                    return runs, stop
        except _TooLong:
            k = len(runs)
            return runs, (f"✗ {name}: the check stopped after {CHECK_SECONDS:g} s, on case {k} of {len(cases)} "
                          f"({runs[-1]['case']['label']}): your function takes too long. The grader limits the time "
                          f"of each call too ({GRADER_CALL_SECONDS:g} s): a hidden case that takes longer counts as "
                          "failed.")
    return runs, None


def _run(name, func, spec, run):
    """Call ``func`` on one case and judge it, filling ``run``; a report when the check must stop."""
    case = run["case"]
    args, kwargs = _decode(case["args"]), _decode(case["kwargs"])
    before = _decode(case["args"]), _decode(case["kwargs"])
    run["args"] = before[0]
    try:
        got = func(*args, **kwargs)
    except NotImplementedError as exc:
        who = _raiser(exc, func)
        if who is None or who == name or who == getattr(func, "__name__", None):
            return f"✗ {name}: not implemented yet (it raises NotImplementedError)"
        if who is not False:  # one of this notebook's graded functions, or one pasted from another notebook
            todo = (f"write {who} first" if who in _PUBLIC else
                    f"paste your {who}, and the functions of yours it calls, into its cell")
            return f"✗ {name}: not implemented yet: {who}, which {name} calls, raises NotImplementedError ({todo})"
        run.update(status="raised", message=f"NotImplementedError: {_one_line(exc, 300)}")
        return None
    except Exception as exc:  # noqa: BLE001 - the student's exception is a result
        run.update(status="raised", message=f"{type(exc).__name__}: {_one_line(exc, 300)}")
        return None
    changed = _changed(func, args, kwargs, before)
    if changed:
        which = "argument" if len(changed) == 1 else "arguments"
        run.update(status="changed", message=f"your function changed its {which} {', '.join(changed)} in place; a "
                   "graded function must leave the arrays it is given as they were (work on a copy)")
        return None
    expected = _decode(case["expected"])
    ok, message = compare(spec["compare"], expected, got, **spec["options"])
    run.update(status="passed" if ok else "wrong", message=message, expected=expected, got=got)
    return None


def _raiser(exc, func):
    """The name of the notebook function that raised ``exc``: the last frame of its traceback
    that runs in the notebook (``func``'s globals). ``False`` when it came from a library (a
    SymPy routine that cannot do something), ``None`` when it cannot be told."""
    home = getattr(func, "__globals__", None)
    tb, last, mine = exc.__traceback__, None, None
    while tb is not None:
        last = tb.tb_frame
        if home is not None and last.f_globals is home:
            mine = last
        tb = tb.tb_next
    if last is None:
        return None
    if home is not None and last is not mine:
        return False
    return _one_line(last.f_code.co_name, 60)


def _changed(func, args, kwargs, before):
    """The names of the arguments the call changed in place."""
    return [_one_line(n, 40) for n in _wire.changed_in_place(args, kwargs, before, lambda: _parameters(func))]


def _parameters(func):
    try:
        return [_one_line(p, 40) for p in _inspect.signature(func).parameters]
    except (TypeError, ValueError):
        return []


def _name(spec, func, runs):
    """The line that names what is wrong, from every case; ``""`` when nothing fits them all."""
    named, generic, hints = _named(spec, func, runs)
    if not named:
        return ""
    if len(named) == 1 and named[0] not in generic:
        return f"This looks like a known mistake, {named[0]}: {hints[named[0]]}"
    raised = all(r["status"] == "raised" for r in runs if r["status"] != "passed")
    return ("Why it raised: " if raised else "What it looks like: ") + "; equally, ".join(hints[n] for n in named) + "."


def _named(spec, func, runs):
    """``(names or None, the generic ones among all names, hint of each name)`` for ``runs``."""
    kind, options = spec["compare"], spec["options"]
    names, hints, generic, records = _parameters(func), {}, set(), []
    for r in runs:
        case = r["case"]
        declared = [(m["name"], m["hint"], known_wrong_value(m["set"], _decode(m["value"]))) for m in case["mistakes"]]
        expected = _decode(case["expected"])
        others = generic_hypotheses(kind, expected, r["args"], names, **options)
        for n, h, _ in declared:
            hints.setdefault(n, h)
        known = {n for n, _, _ in declared}
        others = [o for o in others if o[0] not in known]
        for n, h, _ in others:
            hints.setdefault(n, h)
            generic.add(n)
        matched, found, ruled = [], [], []
        if r["status"] == "wrong":
            for n, _, value in declared + others:
                try:
                    if matches_mistake(kind, expected, value, r["got"], **options):
                        matched.append(n)
                except Exception:  # noqa: BLE001 - a value the comparison chokes on matches nothing
                    pass
            for n, h in findings(kind, expected, r["got"], r["args"], **options):
                hints.setdefault(n, h)
                generic.add(n)
                found.append(n)
        elif r["status"] == "passed":
            ruled = ruled_out(kind, expected, r["args"])
        elif r["status"] == "raised" and (said := explain_raised(r["message"], r["args"], names)):
            hints.setdefault(said[0], said[1])
            generic.add(said[0])
            found.append(said[0])
        # a pass speaks against a mistake only when none of its values would pass too
        wrong_here = [n for n, _, value in declared
                      if r["status"] != "passed" or not may_also_be_right(kind, expected, value, **options)]
        records.append(case_record(r["status"], wrong_here, [n for n, _, _ in others], matched, found, ruled))
    return name_mistake(records), generic, hints


def _digits_for(expected, got):
    """Significant digits at which the differing entries of ``expected`` and ``got`` print differently."""
    try:
        e, g = np.asarray(expected, dtype=float), np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return 6
    if e.shape != g.shape or e.size == 0:
        return 6
    with np.errstate(all="ignore"):
        differ = ~np.isclose(e, g, rtol=1e-6, atol=1e-8)
    return max([_digits_to_tell(a, b) for a, b in zip(e[differ].ravel()[:50], g[differ].ravel()[:50])] or [6])


def _show(value, digits=6):
    """``value`` on one line: numbers with ``digits`` significant digits, those below 1e-12 as 0."""
    if isinstance(value, dict):
        return "(see the message above)"
    if isinstance(value, (bool, np.bool_, str)) or value is None:
        return _one_line(repr(bool(value) if isinstance(value, np.bool_) else value), 300)
    try:
        arr = np.asarray(value, dtype=float)
        text = _nested(arr.tolist(), digits)
    except (TypeError, ValueError):
        if type(value).__module__.startswith("sympy"):  # one line, its floats as the numbers they are
            text = _short(value, 300)
        elif isinstance(value, (tuple, list)) and 0 < len(value) <= 10:  # arrays of different shapes, one by one
            text = ", ".join(_show(v, digits) for v in value)
            text = f"({text})" if isinstance(value, tuple) else f"[{text}]"
        else:
            text = _one_line(repr(value), 300)
    return text if len(text) < 300 else text[:297] + "..."


def _nested(x, digits):
    if isinstance(x, list):
        return "[" + ", ".join(_nested(v, digits) for v in x) + "]"
    return _num(x, digits)
