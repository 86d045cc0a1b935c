"""``jgrade serve --scheduler ADDRESS``: the service's queue graded on a Dask cluster.

The queue stays in the service's database; one dispatcher thread in the service claims
hand-ins from it (``queue.claim``, under a name of this run), sends each one's bytes to the
cluster with its task, as ``jgrade grade --scheduler`` does (``grader.batch.cluster.grade_bytes``:
workers need no view of the course folder), and stores each result as it arrives
(``queue.finish``); the service's publisher writes it into ``DIR/results``. So only the service
writes results, and the guarantees of the local workers hold: a lease renewed while the task is
out (a heartbeat per claim), a hand-in whose task fails (a worker lost, the scheduler giving up)
queued again as a grader failure, and after ``kill -9`` of the service, every hand-in it had out
is queued again at the next start, whatever the cluster still does with the task (its result
has no one to reach: it is graded again, once).

At most twice as many tasks as the cluster has worker threads are out at once (the batch's
window), so workers that join later get work, and the queue's order is kept.
"""

from __future__ import annotations

import sys
import threading
import uuid

from sqlalchemy.orm import sessionmaker

from grader.batch import cluster
from grader.batch.jobs import worker_failed
from grader.options import Options
from grader.service import queue, uploads
from grader.service.course import Course
from grader.service.worker import Heartbeat
from grader.submissions import Submission

#: Seconds the dispatcher waits for a task to finish before it looks at the queue again.
POLL_SECONDS = 0.25


class Dispatcher:
    """Grades the course's queue on the cluster at ``options.scheduler``, in a thread, until :meth:`stop`.

    ``connect`` is :func:`grader.batch.cluster.connect` (which raises ``UsageError`` naming the
    address when no usable cluster answers); the service calls it before it starts serving.
    """

    def __init__(self, course: Course, factory: sessionmaker, options: Options, *, client=None,
                 heartbeat_seconds: float = queue.HEARTBEAT_SECONDS):
        self._course, self._factory, self._options = course, factory, options
        self._client = client if client is not None else cluster.connect(options.scheduler)
        self._heartbeat_seconds = heartbeat_seconds
        self.name = f"dask-{uuid.uuid4().hex[:8]}"
        self.graded = 0
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="jgrade-serve-dask", daemon=True)
        self._thread.start()

    def _submit(self, claimed: queue.Claimed):
        path = uploads.path_of(self._course.uploads, claimed.folder, claimed.notebook)
        data = path.read_bytes()  # the server's own file, under a name it made
        options = self._options.with_(attempt=str(claimed.attempt))
        return self._client.submit(cluster.grade_bytes, claimed.login, path.name, data, claimed.notebook,
                                   self._course.secret, options, key=f"jgrade-serve-{claimed.id}-{uuid.uuid4().hex}",
                                   pure=False)

    def _loop(self) -> None:
        out: dict = {}  # future -> (claim, heartbeat)
        try:
            while not self._stopping.is_set():
                try:
                    while len(out) < cluster._window(self._client):
                        claimed = queue.claim(self._factory, self.name)
                        if claimed is None:
                            break
                        heartbeat = Heartbeat(self._factory, claimed, self.name, self._heartbeat_seconds)
                        try:
                            out[self._submit(claimed)] = (claimed, heartbeat)
                        except Exception as exc:  # noqa: BLE001 - the file or the cluster failed: a grader failure
                            heartbeat.stop()
                            queue.finish(self._factory, claimed, self._failed(claimed, exc), self.name)
                    done = [fut for fut in out if fut.done()]
                    if not done:
                        self._stopping.wait(POLL_SECONDS)
                        continue
                    for fut in done:
                        claimed, heartbeat = out.pop(fut)
                        try:
                            result = fut.result()
                        except Exception as exc:  # noqa: BLE001 - a lost worker (KilledWorker) grades nothing
                            result = self._failed(claimed, exc)
                        fut.release()
                        heartbeat.stop()
                        queue.finish(self._factory, claimed, result, self.name)
                        self.graded += 1
                except Exception as exc:  # noqa: BLE001 - the database or the scheduler failed: say so, go on
                    # what is out keeps its lease while its heartbeat runs; what is lost is queued again when it runs out
                    print(f"jgrade serve: the Dask dispatcher: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
                    self._stopping.wait(5 * POLL_SECONDS)
        finally:
            for fut, (claimed, heartbeat) in out.items():
                heartbeat.stop()
                fut.cancel()
            if out:  # stopped with tasks out: each is queued again now, not when its lease runs out
                queue.requeue_abandoned(self._factory, worker=self.name)

    def _failed(self, claimed: queue.Claimed, exc: BaseException):
        path = uploads.path_of(self._course.uploads, claimed.folder, claimed.notebook)
        return worker_failed(Submission(claimed.login, path), claimed.notebook, exc)

    def stop(self) -> None:
        self._stopping.set()
        self._thread.join(timeout=60)
        self._client.close()

