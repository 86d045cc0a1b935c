"""Grading on a Dask cluster (``jgrade grade --scheduler ADDRESS``): one task per submission.

This process (the client) reads each submission and sends its bytes with its task, so workers
need no view of the submissions folder; a worker writes them into a temporary folder under the
file's own name and grades that file with :func:`grader.pipeline.grade_notebook`, exactly as a
local run does, so the result is the same. Only the client writes result files and the
gradebook, one result at a time as each arrives.

What workers need and get:

* this project and the kernel environment (``.venv-kernel``) installed, as on the instructor's
  machine; a worker that cannot import the grader, or runs another version of it, is refused
  when connecting;
* the instructor's secret, which travels with every task through the scheduler to the workers:
  run the cluster on machines and a network you trust (or a ``tls://`` scheduler).

When a worker dies while grading a submission, the scheduler gives its task to another worker
(``distributed.scheduler.allowed-failures`` times, 3 by default); when it gives up, the
submission is an infrastructure failure (not stored in the gradebook, regraded next run), as in
a local batch, and the batch goes on.
"""

from __future__ import annotations

import gc
import tempfile
import uuid
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from grader import __version__
from grader.batch.jobs import grade_job, worker_failed
from grader.options import Options
from grader.results import SubmissionResult
from grader.submissions import Submission, UsageError

#: Seconds to reach the scheduler, then to wait for its first worker.
CONNECT_TIMEOUT = 10.0
WORKER_TIMEOUT = 30.0


def connect(address: str):
    """A ``distributed.Client`` of the scheduler at ``address`` with at least one usable worker.

    Raises :class:`UsageError`, naming the address, when ``distributed`` is not installed, the
    scheduler cannot be reached, no worker joins it, or a worker cannot run this grader.
    """
    try:
        from distributed import Client
    except ImportError:
        raise UsageError("--scheduler needs Dask's 'distributed' package, which is not installed: "
                         "pip install 'jacobian-course[cluster]'") from None
    problem = None
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        problem = f"{type(exc).__name__}: {exc}"
    if problem is not None:
        gc.collect()  # the half-made Client closes now, quietly, rather than at exit with a traceback
        raise UsageError(f"--scheduler {address}: cannot reach a Dask scheduler there ({problem})")
    try:
        try:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except TimeoutError:
            raise UsageError(f"--scheduler {address}: no worker joined the scheduler within {WORKER_TIMEOUT:g} s "
                             f"(start one with: dask worker {address})") from None
        try:
            versions = client.run(worker_version)
        except Exception as exc:  # noqa: BLE001 - whatever a worker without the grader raises
            raise UsageError(f"--scheduler {address}: a worker cannot run the grader ({type(exc).__name__}: {exc}); "
                             "install this project on every worker") from None
        other = {worker: v for worker, v in versions.items() if v != __version__}
        if other:
            raise UsageError(f"--scheduler {address}: worker(s) run another grader version than this one "
                             f"({__version__}): " + ", ".join(f"{w} has {v}" for w, v in sorted(other.items())))
    except BaseException:
        client.close()
        raise
    return client


def worker_version() -> str:
    """The grader version on a worker (run there by :func:`connect`)."""
    return __version__


def grade(todo: list[tuple[Submission, str]], names: dict[Submission, str], secret: bytes,
          options: Options) -> Iterator[tuple[Submission, str, SubmissionResult]]:
    """Grade ``todo`` (submission, content hash) on ``options.scheduler``; yield each result as it completes.

    Yields ``(submission, digest, result)``; a result is what :func:`grader.batch.jobs.grade_job`
    returns locally, or an infrastructure failure when the task itself failed (a dead worker).
    At most twice as many tasks as the cluster has worker threads are out at once, so that the
    scheduler never holds the whole class's notebooks and workers that join later get work.
    """
    from distributed import as_completed

    client = connect(options.scheduler)
    try:
        waiting = deque(todo)
        out: dict = {}  # future -> (submission, digest)
        arrived = as_completed(loop=client.loop)
        while waiting or out:
            room = _window(client) - len(out)
            while waiting and room > 0:
                sub, digest = waiting.popleft()
                data = _read(sub.path, options)
                if data is None:  # unreadable or over the size limit: refused before any kernel, so here
                    yield sub, digest, grade_job(sub, names[sub], secret, options)
                    continue
                key = f"jgrade-{sub.student}/{names[sub]}-{uuid.uuid4().hex}"
                fut = client.submit(grade_bytes, sub.student, sub.path.name, data, names[sub], secret, options,
                                    key=key, pure=False)
                out[fut] = (sub, digest)
                arrived.add(fut)
                room -= 1
            if not out:
                continue
            fut = next(arrived)
            sub, digest = out.pop(fut)
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - a dead worker (KilledWorker) grades nothing
                result = worker_failed(sub, names[sub], exc)
            fut.release()
            yield sub, digest, result
    finally:
        client.close()


def grade_bytes(student: str, filename: str, data: bytes, name: str, secret: bytes, options: Options) -> SubmissionResult:
    """On a worker: grade a submission sent as bytes, from a temporary file of the same name.

    The file lives in the worker's own folder, which Dask clears should the worker be killed.
    """
    from distributed import get_worker

    with tempfile.TemporaryDirectory(prefix="jgrade-submission-", dir=get_worker().local_directory) as folder:
        path = Path(folder) / filename
        path.write_bytes(data)
        return grade_job(Submission(student, path), name, secret, options)


def _window(client) -> int:
    """How many tasks may be out at once: two per worker thread the cluster has now."""
    return 2 * max(1, sum(client.nthreads().values()))


def _read(path: Path, options: Options) -> bytes | None:
    """The submission's bytes, or ``None`` when ``grade_notebook`` would refuse it unread."""
    try:
        if path.stat().st_size > options.max_notebook_bytes:
            return None
        return path.read_bytes()
    except OSError:
        return None
