"""The batch's progress line on the terminal: how many graded, how many could not be, and when it ends."""

from __future__ import annotations

import time

from grader.results import SubmissionResult


class Progress:
    def __init__(self, total: int, already: int, stream):
        self.total, self.count, self.stream = total, already, stream
        self.errors = 0
        self.start = time.time()
        self.fresh = 0
        self._draw("")

    def step(self, result: SubmissionResult) -> None:
        self.count += 1
        self.fresh += 1
        self.errors += not result.graded
        self._draw(f"{result.student}/{result.notebook}")

    def _draw(self, last: str) -> None:
        if self.stream is None:
            return
        elapsed = time.time() - self.start
        left = self.total - self.count
        eta = f"{int(elapsed / self.fresh * left)}s" if self.fresh else "?"
        width = 24
        filled = int(width * self.count / self.total) if self.total else width
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.count}/{self.total} graded"
                          f" · {self.errors} could not be graded · ETA {eta} {last[:40]:<40}")
        self.stream.flush()

    def close(self) -> None:
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()
