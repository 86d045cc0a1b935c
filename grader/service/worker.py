"""A grading worker: a process of its own that loops claim, grade, store.

It grades exactly as ``jgrade grade`` does (``grader.batch.jobs.grade_job``, which is
``pipeline.grade_notebook`` with a grader failure made a result), with ``Options.attempt`` the
hand-in's attempt number, so each attempt draws hidden cases of its own. It dies with the
service (``grader.batch.local.start_worker``: ``die_with``, then its warm parent), and its
sandboxes die with it: a service killed with ``kill -9`` leaves no worker grading behind it,
and the hand-in it held is put back in the queue when the service starts again.

In the service a worker stores the result and leaves publishing it (into ``DIR/results``, where
``jgrade report`` reads) to the service's publisher (``command._Publisher``), which publishes what
every worker graded in rounds: publishing one hand-in rewrites the class's ``grades.csv`` from
the whole gradebook, a cost that grows with the class, and paid per hand-in it took a share of
the workers' time that grew with the class (``make bench-serve`` measures it). The
student's own pages read the result from the database, the moment :func:`queue.finish` commits it.

A worker is held to a core of its own when there are as many cores as workers (as ``jgrade
grade``'s are, ``local._cores_for``), and so are its warm parent and kernels.

While it grades, a heartbeat thread renews the claim's lease (``queue.renew``) every
``queue.HEARTBEAT_SECONDS``, and stops once the claim no longer holds the hand-in: a worker
that dies where the service cannot see it (another machine) stops renewing, and its hand-in
is queued again when the lease runs out; it could not store a result if it came back.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from pathlib import Path

from sqlalchemy.orm import sessionmaker

from grader.batch import jobs, local
from grader.options import Options
from grader.service import models, publish, queue, uploads
from grader.service.course import Course
from grader.submissions import Submission

#: Seconds an idle worker waits before it looks at the queue again.
POLL_SECONDS = 0.25


class Heartbeat:
    """Renews the lease of ``claimed`` every ``every`` seconds, in a thread, until :meth:`stop` or
    until the claim has lost its hand-in (``lost``); a database error is said and tried again."""

    def __init__(self, factory: sessionmaker, claimed: queue.Claimed, worker: str, every: float):
        self.lost = False
        self.beats = 0
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._beat, args=(factory, claimed, worker, every),
                                        name=f"jgrade-lease-{claimed.id}", daemon=True)
        self._thread.start()

    def _beat(self, factory, claimed, worker, every) -> None:
        while not self._stopping.wait(every):
            try:
                if not queue.renew(factory, claimed, worker):
                    self.lost = True
                    return
                self.beats += 1
            except Exception as exc:  # noqa: BLE001 - the database is away: the lease may run out, finish says so
                print(f"jgrade serve: worker {worker}: lease of hand-in {claimed.id} not renewed: "
                      f"{type(exc).__name__}: {exc}", file=sys.stderr, flush=True)

    def stop(self) -> None:
        self._stopping.set()
        self._thread.join(timeout=60)


def grade_one(factory: sessionmaker, course: Course, claimed: queue.Claimed, worker: str, options: Options,
              grade=jobs.grade_job, heartbeat_seconds: float = queue.HEARTBEAT_SECONDS,
              publish_now: bool = True) -> str:
    """Grade the hand-in ``claimed`` (renewing its lease meanwhile), store its result and (with
    ``publish_now``) publish it; returns its new state. Without ``publish_now`` the result is left
    unpublished (``Submission.published`` false) for the service's publisher."""
    path = uploads.path_of(course.uploads, claimed.folder, claimed.notebook)
    heartbeat = Heartbeat(factory, claimed, worker, heartbeat_seconds)
    try:
        result = grade(Submission(claimed.login, path), claimed.notebook, course.secret,
                       options.with_(attempt=str(claimed.attempt)))
    finally:
        heartbeat.stop()
    state = queue.finish(factory, claimed, result, worker)
    if state == "graded" and publish_now:
        with factory() as db:
            student_id = db.get(models.Submission, claimed.id).student_id
        publish.publish(factory, course.folder, course.secret, course.settings, student_id, claimed.notebook)
    return state


def run(folder: str, url: str, name: str, parent: int, options: Options, core: int | None = None) -> None:
    """A worker process's whole life (``multiprocessing``'s target): until the service ends; held
    to ``core`` (and its warm parent and kernels with it) when one is given."""
    if core is not None:
        try:
            os.sched_setaffinity(0, {core})
        except OSError:  # the core went offline, or this system refuses: the worker stays free
            pass
    local.start_worker(options, None, None, parent)
    course = Course.open(Path(folder))
    factory = sessionmaker(models.engine_for(url), expire_on_commit=False)
    while True:
        try:
            claimed = queue.claim(factory, name)
            if claimed is None:
                time.sleep(POLL_SECONDS)
                continue
            grade_one(factory, course, claimed, name, options, publish_now=False)  # the service publishes
        except Exception as exc:  # noqa: BLE001 - the database or the results folder failed: say so, go on
            # a hand-in this worker held is queued again when its lease runs out (no heartbeat renews it now)
            print(f"jgrade serve: worker {name}: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
            time.sleep(5 * POLL_SECONDS)
