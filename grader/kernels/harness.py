# The grader's harness, sent by source into a submission's kernel after its notebook ran.
# It is never imported by the grader. It calls the student's graded functions on the cases it
# is given and publishes each result as JSON display data, one message per case, so a case
# that hangs or kills the kernel loses only itself. Judging happens in the grader's process;
# whatever this code or the student's code does here can only change the student's own answers.
# Values cross in the wire format of ``exercises/wire.py``, whose very source comes before this
# file, as ``__jgrade_wire_source`` (``grader/kernels/session.py`` builds ``HARNESS`` so): the
# install runs it as a module of its own, which the student's names cannot reach by accident.
# (Imported as a module, as the test collector does, there is no wire source: nothing is installed then.)
def __jgrade_install(mime, max_bytes, call_timeout, wire_source=globals().get("__jgrade_wire_source")):
    import inspect, json, signal, time, types

    wire = types.ModuleType("jgrade_wire")
    exec(compile(wire_source, "jgrade_wire", "exec", dont_inherit=True), wire.__dict__)  # noqa: S102 - the grader's own source
    _np, _decode, _limits = wire.np, wire.decode, wire.Limits(items=max_bytes // 8)
    _dumps, _loads, _publish = json.dumps, json.loads, get_ipython().display_pub.publish
    _perf = time.perf_counter
    _signal, _setitimer, _SIGALRM, _ITIMER_REAL = signal.signal, signal.setitimer, signal.SIGALRM, signal.ITIMER_REAL
    user_ns = get_ipython().user_ns

    def _encode(value):
        return wire.encode(value, _limits)

    class _CallTimeout(BaseException):
        pass

    def _on_alarm(signum, frame):
        raise _CallTimeout()

    def _parameters(func):
        try:
            return list(inspect.signature(func).parameters)
        except Exception:  # noqa: BLE001
            return []

    def _changed(func, args, kwargs, before):
        """The names of the arguments the call changed in place."""
        return wire.changed_in_place(args, kwargs, before, lambda: _parameters(func))

    def _send(payload):
        _publish(data={mime: payload}, metadata={})

    def call_cases(name, cases_json, first):
        cases = _loads(cases_json)
        func = user_ns.get(name)
        timeouts = 0
        for index in range(first, len(cases)):
            case = cases[index]
            if timeouts >= 2:  # it hangs every time: do not spend a timeout on each case
                _send({"index": index, "status": "timeout", "message": "not run: the two cases before it timed out"})
                continue
            if func is None or not callable(func):
                what = "not defined" if func is None else f"a {type(func).__name__}, not a function"
                _send({"index": index, "status": "missing", "message": f"{name} is {what} after the notebook ran"})
                continue
            args, kwargs = _decode(case["args"]), _decode(case["kwargs"])
            before = _decode(case["args"]), _decode(case["kwargs"])
            start = _perf()
            old = _signal(_SIGALRM, _on_alarm)
            _setitimer(_ITIMER_REAL, call_timeout)
            try:
                try:
                    value = func(*args, **kwargs)
                    seconds = _perf() - start
                except _CallTimeout:
                    raise
                except BaseException as exc:  # noqa: BLE001 - a student's exception is a result
                    if isinstance(exc, KeyboardInterrupt):
                        raise
                    kind = "not_implemented" if isinstance(exc, NotImplementedError) else "raised"
                    _send({"index": index, "status": kind, "message": f"{type(exc).__name__}: {str(exc)[:500]}"})
                    continue
                try:  # still under the alarm: encoding a strange object may hang too
                    reply = {"index": index, "status": "returned", "value": _encode(value), "seconds": seconds}
                    changed = _changed(func, args, kwargs, before)
                    if changed:
                        reply["changed"] = changed
                    text = _dumps(reply)
                except _CallTimeout:
                    raise
                except Exception as exc:  # noqa: BLE001
                    _send({"index": index, "status": "bad_output", "message": f"the returned value cannot be sent: {str(exc)[:200]}"})
                    continue
                if len(text) > max_bytes:
                    _send({"index": index, "status": "bad_output",
                           "message": f"the returned value is too large ({len(text)} bytes encoded, limit {max_bytes})"})
                else:
                    _publish(data={mime: text}, metadata={})
                timeouts = 0
            except _CallTimeout:
                timeouts += 1
                _send({"index": index, "status": "timeout", "message": f"the call took longer than {call_timeout:g} s"})
            finally:
                _setitimer(_ITIMER_REAL, 0)
                _signal(_SIGALRM, old)

    return call_cases


globals().pop("__jgrade_wire_source", None)
