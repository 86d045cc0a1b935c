# Public checks: run a few fixed cases on your function and say what is right and what is not.
# The expected values were computed when this notebook was released; nothing here needs the
# course's reference implementation. A check never raises, so "Run All" reaches the end.
import json as _json


def _decode(value):
    """Turn the stored JSON back into Python values (arrays, tuples, SymPy objects)."""
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, dict):
        kind = value.get("_type")
        if kind == "ndarray":
            return np.array(value["data"], dtype=float).reshape(value["shape"])
        if kind == "tuple":
            return tuple(_decode(v) for v in value["items"])
        if kind == "float":
            return float(value["value"])
        if kind == "sympy":
            import sympy

            return sympy.sympify(value["srepr"])  # our own released data, not a student's
        return {k: _decode(v) for k, v in value.items()}
    return value


def check(name, func):
    """Run the public cases of ``name`` on ``func`` and print a short report."""
    try:
        _check(name, func)
    except Exception as exc:  # a check must never stop the notebook
        print(f"{name}: the check itself failed ({type(exc).__name__}: {exc})")


def _check(name, func):
    spec = _PUBLIC.get(name)
    if spec is None:
        print(f"{name}: no public cases for this function")
        return
    if not callable(func):
        print(f"{name}: expected a function, got {type(func).__name__}")
        return
    cases = spec["cases"]
    for k, case in enumerate(cases, start=1):
        args, kwargs = _decode(case["args"]), _decode(case["kwargs"])
        try:
            got = func(*args, **kwargs)
        except NotImplementedError:
            print(f"{name}: not implemented yet (it raises NotImplementedError)")
            return
        except Exception as exc:
            print(f"✗ {name}: case {k} of {len(cases)} ({case['label']}) raised {type(exc).__name__}: {exc}")
            return
        expected = _decode(case["expected"])
        ok, message = compare(spec["compare"], expected, got, **spec["options"])
        if not ok:
            print(f"✗ {name}: case {k} of {len(cases)} failed: {case['label']}")
            print(f"    {message}")
            print(f"    expected: {_show(expected)}")
            print(f"    got:      {_show(got)}")
            for mistake in case["mistakes"]:
                if matches_mistake(spec["compare"], expected, _decode(mistake["value"]), got, **spec["options"]):
                    print(f"    This looks like a known mistake, {mistake['name']}: {mistake['hint']}")
                    break
            return
    print(f"✓ {name}: all {len(cases)} public cases pass. (The grader will try many more.)")


def _show(value):
    if isinstance(value, dict):
        return "(see the message above)"
    try:
        text = repr(np.round(np.asarray(value, dtype=float), 6).tolist()) if not isinstance(value, (bool, str)) else repr(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) < 300 else text[:297] + "..."
