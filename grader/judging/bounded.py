"""Work on values from a student's kernel, in a child process with a time and memory bound.

Decoding and comparing a SymPy value can cost anything the student likes: a tower of powers
such as ``((10**1000)**1000)**1000`` is a number with a billion digits, and Python computes it
in C without ever returning to the interpreter, so no signal or thread can stop it. Such work
therefore runs in a forked child of the grader (it inherits the planned cases and expected
values, nothing is sent to it) under an address-space and a CPU-time limit, and the grader
kills it when one item takes longer than its wall-clock bound. An item that runs out of its
bound has a result of its own (``on_overrun``); the other items go on in a fresh child.

Only JSON comes back from the child, one line per item, as ``[position, result]``.
"""

from __future__ import annotations

import gc
import json
import os
import resource
import select
import signal
import time
from collections.abc import Callable, Iterable
from typing import Any

#: The child's address space beyond what the grader has mapped when it forks.
EXTRA_MEMORY_MIB = 1024


def run_bounded(work: Callable[[Any], Any], items: list, *, seconds: float, total_seconds: float,
                on_overrun: Callable[[Any, str], Any]) -> list:
    """``[work(item) for item in items]``, each call in a child process under a bound.

    ``work`` must return something ``json.dumps`` can write. ``seconds`` bounds one item (wall
    clock), ``total_seconds`` all of them; an item past its bound, or every item left once the
    total is spent, gets ``on_overrun(item, why)`` instead. A child that dies (out of memory,
    a crash) costs the item it was working on, likewise.

    Examples
    --------
    >>> run_bounded(lambda x: x * x, [1, 2, 3], seconds=5, total_seconds=10, on_overrun=lambda x, why: None)
    [1, 4, 9]
    """
    results: list = [None] * len(items)
    done = [False] * len(items)
    deadline = time.monotonic() + total_seconds
    position = 0
    while position < len(items):
        if time.monotonic() >= deadline:
            why = f"judging this task's answers took longer than {total_seconds:g} s in all"
            for k in range(position, len(items)):
                results[k], done[k] = on_overrun(items[k], why), True
            break
        for k, value in _child(work, items, position, seconds, deadline):
            if value is _OVERRUN:
                results[k] = on_overrun(items[k], f"judging this answer took longer than {seconds:g} s "
                                        "or more memory than the grader allows")
            else:
                results[k] = value
            done[k] = True
        while position < len(items) and done[position]:
            position += 1
    return results


_OVERRUN = object()


def _child(work, items, start: int, seconds: float, deadline: float) -> Iterable[tuple[int, Any]]:
    """Run ``work`` on ``items[start:]`` in one child; yield ``(position, result)`` as they come.

    Stops at the first item that overruns (yielded as ``_OVERRUN``) or when the child dies.
    """
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: judge, write one line per item, leave without cleaning up the parent's state
        code = 0
        gc.disable()  # short-lived: a collection would walk, and so copy, every page shared with the grader
        try:
            os.close(read_fd)
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            _limit_self(seconds, deadline)
            with os.fdopen(write_fd, "w", buffering=1) as out:
                for k in range(start, len(items)):
                    out.write(json.dumps([k, work(items[k])]) + "\n")
        except BaseException:  # noqa: BLE001 - whatever happens here, the parent sees a child that stopped
            code = 1
        os._exit(code)
    os.close(write_fd)
    buffer = b""
    expected = start
    item_deadline = min(time.monotonic() + seconds, deadline)
    try:
        while expected < len(items):
            wait = item_deadline - time.monotonic()
            ready = select.select([read_fd], [], [], max(wait, 0))[0] if wait > 0 else []
            if not ready:
                yield expected, _OVERRUN
                return
            chunk = os.read(read_fd, 1 << 16)
            if not chunk:  # the child died (memory, CPU time) on the item it was working on
                yield expected, _OVERRUN
                return
            buffer += chunk
            *lines, buffer = buffer.split(b"\n")
            for line in lines:
                k, value = json.loads(line)
                yield k, value
                expected = k + 1
                item_deadline = min(time.monotonic() + seconds, deadline)
    finally:
        os.close(read_fd)
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(pid, 0)


def _limit_self(seconds: float, deadline: float) -> None:
    """Bound this (child) process: its address space and its CPU time."""
    mapped = _mapped_bytes()
    if mapped:
        limit = mapped + EXTRA_MEMORY_MIB * 1024 * 1024
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    cpu = int(max(1.0, deadline - time.monotonic())) + 1  # a forked child's CPU time starts at zero
    soft, hard = resource.getrlimit(resource.RLIMIT_CPU)
    if hard == resource.RLIM_INFINITY or cpu < hard:
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, hard))


def _mapped_bytes() -> int:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0
