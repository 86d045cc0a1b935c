"""Where a process tree's CPU time goes, by level: for ``make bench-serve``'s figures.

``jgrade grade`` and ``jgrade serve`` have the same shape under their first process: the
process itself (the batch; the web service and its publisher), its workers one level down, and
below each worker its grading sandboxes (a tether, bubblewrap, a warm parent and the kernels it
forks). :class:`TreeCPU` samples the tree in a thread and keeps each process's own user and
system seconds as last seen. The first two levels live as long as the command, so their
figures are exact to a sample; a kernel lives about a second and is killed with its sandbox
(never reaped by a process that could count it), so the sandboxes' figure is a lower bound.
Comparing the two commands level by level says whether the service grades more slowly or
spends more beside the grading.

Examples
--------
>>> import os, subprocess, sys
>>> child = subprocess.Popen([sys.executable, "-c", "import time; x = sum(range(3 * 10**7)); time.sleep(0.5)"])
>>> cpu = TreeCPU(os.getpid(), every=0.05)
>>> _ = child.wait(); seconds = cpu.stop()
>>> sorted(seconds) == sorted(LEVEL_NAMES) and seconds["workers"] > 0.1
True
"""

from __future__ import annotations

import threading

import psutil

LEVEL_NAMES = ("itself", "workers", "sandboxes")


class TreeCPU:
    """Samples the CPU time of ``root``'s tree every ``every`` seconds until :meth:`stop`."""

    def __init__(self, root: int, every: float = 1.0):
        self._root = root
        self._every = every
        self._seen: dict[tuple[int, float], tuple[int, float]] = {}  # (pid, start) -> (level, seconds)
        self._stopping = threading.Event()
        self._sample()
        self._thread = threading.Thread(target=self._run, name="jgrade-bench-cpu", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stopping.wait(self._every):
            self._sample()

    def _sample(self) -> None:
        try:
            level = [(psutil.Process(self._root), 0)]
        except psutil.NoSuchProcess:
            return
        while level:
            below = []
            for process, depth in level:
                try:
                    with process.oneshot():
                        t = process.cpu_times()
                        key = (process.pid, process.create_time())
                    children = process.children()
                except psutil.Error:  # ended meanwhile: its last sample stands
                    continue
                self._seen[key] = (min(depth, 2), t.user + t.system)
                below += [(c, depth + 1) for c in children]
            level = below

    def stop(self) -> dict[str, float]:
        """Sample once more, stop, and return the seconds of each level (``LEVEL_NAMES``)."""
        self._sample()
        self._stopping.set()
        self._thread.join(timeout=10)
        totals = dict.fromkeys(LEVEL_NAMES, 0.0)
        for level, seconds in self._seen.values():
            totals[LEVEL_NAMES[level]] += seconds
        return {name: round(seconds, 2) for name, seconds in totals.items()}
