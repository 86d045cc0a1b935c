"""The fixtures of the service's tests: ``bench`` (the bench itself is ``servicebench.py``), and
``postgres``, a throwaway PostgreSQL cluster for the session (never a mock).

The cluster is Debian's ``initdb`` and ``postgres`` (``tools/install-postgres.sh`` installs them),
run from a temporary folder that holds its data and its Unix socket, with no TCP port; as
``nobody`` when the tests run as root (PostgreSQL refuses to run as root). It is stopped at
the end of the session however the session ends, and dies with the test process.
"""

from __future__ import annotations

import ctypes
import glob
import os
import pwd
import shutil
import signal
import subprocess
import tempfile
import time
import uuid
from pathlib import Path

import pytest

from servicebench import Bench, new_bench

#: Seconds the cluster may take to be made and to start, and to stop.
START_SECONDS = 60
STOP_SECONDS = 15


@pytest.fixture()
def bench(tmp_path) -> Bench:
    return new_bench(tmp_path / "course")


def postgres_bin() -> Path | None:
    """The folder of ``initdb`` and ``postgres``: on ``PATH``, else Debian's newest under ``/usr/lib/postgresql``."""
    on_path = shutil.which("initdb")
    if on_path and shutil.which("postgres"):
        return Path(os.path.realpath(on_path)).parent
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/postgres"), key=lambda p: int(Path(p).parts[-3]) if
                   Path(p).parts[-3].isdigit() else 0)
    return Path(found[-1]).parent if found and Path(found[-1]).with_name("initdb").exists() else None


class Cluster:
    """A running throwaway cluster; :meth:`new_database` gives each test a database of its own."""

    def __init__(self, bindir: Path, folder: Path, user: str | None):
        self.bindir, self.folder, self.user = bindir, folder, user
        self.data, self.socket = folder / "data", folder
        self.process: subprocess.Popen | None = None
        self.log = folder / "postgres.log"

    def _as_user(self) -> dict:
        if self.user is None:
            return {}
        entry = pwd.getpwnam(self.user)
        return {"user": entry.pw_uid, "group": entry.pw_gid, "extra_groups": []}

    def start(self) -> None:
        deadline = time.monotonic() + START_SECONDS
        subprocess.run([str(self.bindir / "initdb"), "-D", str(self.data), "-U", "jgrade", "--auth=trust",
                        "--no-sync", "-E", "UTF8", "--locale=C"], check=True, capture_output=True,
                       timeout=START_SECONDS, cwd=self.folder, **self._as_user())
        with open(self.log, "wb") as log:
            # a throwaway cluster: no fsync, no TCP port, the socket in the cluster's own folder
            self.process = subprocess.Popen(
                [str(self.bindir / "postgres"), "-D", str(self.data), "-k", str(self.socket), "-c", "listen_addresses=",
                 "-c", "fsync=off", "-c", "synchronous_commit=off", "-c", "full_page_writes=off",
                 "-c", "max_connections=60"], stdout=log, stderr=subprocess.STDOUT, cwd=self.folder,
                preexec_fn=_die_with_parent, **self._as_user())
        import psycopg

        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"postgres ended at start (exit {self.process.returncode}): "
                                   f"{self.log.read_text(errors='replace')[-2000:]}")
            try:
                psycopg.connect(self._dsn("postgres"), connect_timeout=2).close()
                return
            except psycopg.OperationalError:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"postgres did not accept connections within {START_SECONDS} s: "
                                       f"{self.log.read_text(errors='replace')[-2000:]}") from None
                time.sleep(0.1)

    def _dsn(self, database: str) -> str:
        return f"host={self.socket} user=jgrade dbname={database}"

    def url(self, database: str) -> str:
        """The SQLAlchemy URL of ``database`` (the form ``jgrade serve --database`` takes)."""
        return f"postgresql://jgrade@/{database}?host={self.socket}"

    def new_database(self) -> str:
        """A new, empty database; its URL."""
        import psycopg
        from psycopg import sql

        name = f"t_{uuid.uuid4().hex[:12]}"
        with psycopg.connect(self._dsn("postgres"), autocommit=True) as connection:
            connection.execute(sql.SQL("CREATE DATABASE {} STRATEGY FILE_COPY").format(sql.Identifier(name)))
        return self.url(name)

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)  # "fast" shutdown: clients are disconnected
            try:
                self.process.wait(timeout=STOP_SECONDS)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=STOP_SECONDS)
        shutil.rmtree(self.folder, ignore_errors=True)


def _die_with_parent() -> None:
    """In the postgres process before it runs: SIGKILL when the test process ends (``prctl``)."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG, after the change of user (it clears it)


@pytest.fixture(scope="session")
def postgres():
    """A PostgreSQL cluster for the session; the tests that take it are skipped, saying why, where
    no ``initdb`` and ``postgres`` are installed."""
    bindir = postgres_bin()
    if bindir is None:
        pytest.skip("PostgreSQL is not installed (no initdb and postgres on PATH or under /usr/lib/postgresql/*/bin;"
                    " tools/install-postgres.sh installs Debian's)")
    try:
        import psycopg  # noqa: F401
    except ImportError:
        pytest.skip("psycopg is not installed (the 'service' extra; make setup installs it)")
    user = None
    if os.geteuid() == 0:
        user = "nobody"  # postgres refuses to run as root
    folder = Path(tempfile.mkdtemp(prefix="jgrade-pg-"))  # not under pytest's root-only folder: nobody reads it
    if user is not None:
        entry = pwd.getpwnam(user)
        os.chown(folder, entry.pw_uid, entry.pw_gid)
    cluster = Cluster(bindir, folder, user)
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()
