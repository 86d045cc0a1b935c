"""A submission's kernel: run its notebook as the student left it, then call its functions.

Built on nbclient's ``NotebookClient``. The three failures nbclient tells apart are kept apart
here: a cell that raises is the student's business (the run goes on), a cell that times out is
interrupted (and its kernel restarted if it does not answer), and a kernel that dies is
restarted with the notebook re-run without the cell that killed it.
"""

from __future__ import annotations

import asyncio
import json
import math
import os
import secrets
import shutil
import subprocess
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from queue import Empty

import zmq
import zmq.asyncio
from jupyter_client.asynchronous import AsyncKernelClient
from jupyter_client.manager import AsyncKernelManager
from jupyter_core.utils import run_sync
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionComplete, CellTimeoutError, DeadKernelError

from grader.kernels import sandbox
from grader.kernels import warm as warm_kernels
from grader.options import Options

HARNESS = (Path(__file__).resolve().parent / "harness.py").read_text(encoding="utf-8")
MIME = "application/x-jgrade-result+json"


class KernelLost(Exception):
    """The kernel died or stopped answering; it has to be restarted."""

    def __init__(self, reason: str, cell_index: int | None = None):
        super().__init__(reason)
        self.reason = reason
        self.cell_index = cell_index


class KernelStartFailed(RuntimeError):
    """No kernel could be started for a submission: the grader's failure, not the student's."""


@dataclass
class SessionLog:
    """What happened while the notebook ran: for the instructor's eyes and the feedback."""

    cells_run: int = 0
    cells_raised: list[int] = field(default_factory=list)
    cells_timed_out: list[int] = field(default_factory=list)
    cells_killed_kernel: list[int] = field(default_factory=list)
    restarts: int = 0
    seconds: float = 0.0
    output_dropped: bool = False
    #: cells not run because the run had spent its budget (``Options.notebook_seconds``)
    cells_over_budget: list[int] = field(default_factory=list)
    #: the kernel's processes together passed the memory limit and were killed
    memory_killed: bool = False
    #: what held the kernel's process tree to its limits: "cgroup v1", "cgroup v2", "watchdog", or "" (none)
    memory_guard: str = ""


class SandboxKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel command comes from ``sandbox.command``, or whose kernel is
    forked by a warm parent when ``warm_provisioner`` is set (see ``warm.py``)."""

    sandbox_command: list[str] = []
    kernel_uid: int | None = None
    warm_provisioner: "warm_kernels.WarmProvisioner | None" = None
    #: ZeroMQ options for every socket to the kernel: this manager's and its clients'
    socket_options: dict[int, int] = {}

    def _context_default(self) -> zmq.asyncio.Context:
        return _with_options(super()._context_default(), self.socket_options)

    async def _async_wait(self, pollinterval: float = 0.1) -> None:
        # a killed kernel is gone within milliseconds: look every 10 ms, not every 100
        await super()._async_wait(pollinterval=min(pollinterval, 0.01))

    async def _async_pre_start_kernel(self, **kw):
        if self.warm_provisioner is not None and self.provisioner is None:
            self.kernel_id = self.kernel_id or kw.pop("kernel_id", None) or str(uuid.uuid4())
            p = self.provisioner = self.warm_provisioner
            p.kernel_id, p.kernel_spec, p.parent = self.kernel_id, self.kernel_spec, self
        return await super()._async_pre_start_kernel(**kw)

    def format_kernel_cmd(self, extra_arguments=None) -> list[str]:
        if self.kernel_uid is not None:  # the connection file was just written, readable by root only
            os.chown(self.connection_file, self.kernel_uid, self.kernel_uid)
        return list(self.sandbox_command)


def _with_options(context: zmq.asyncio.Context, options: dict[int, int]) -> zmq.asyncio.Context:
    for option, value in options.items():
        context.setsockopt(option, value)
    return context


class ReadyClient(AsyncKernelClient):
    """jupyter_client's client, without the fixed 0.2 s wait for more startup messages once the
    kernel has answered (everything the grader runs is matched to its own request anyway)."""

    def _context_default(self) -> zmq.asyncio.Context:
        # a client makes a context of its own: it gets its manager's socket options too
        return _with_options(super()._context_default(), getattr(self.parent, "socket_options", {}))

    async def _async_wait_for_ready(self, timeout: float | None = None) -> None:
        deadline = time.monotonic() + (timeout if timeout is not None else float("inf"))
        while True:
            self.kernel_info()
            try:
                msg = await self.shell_channel.get_msg(timeout=1)
            except Empty:
                msg = None
            if msg is not None and msg["msg_type"] == "kernel_info_reply":
                try:  # IOPub is connected once the kernel's status for that request arrives
                    await self.iopub_channel.get_msg(timeout=0.2)
                except Empty:
                    pass
                else:
                    self._handle_kernel_info_reply(msg)
                    break
            if not await self._async_is_alive():
                raise RuntimeError("Kernel died before replying to kernel_info")
            if time.monotonic() > deadline:
                raise RuntimeError(f"Kernel didn't respond in {timeout:g} seconds")
        while True:  # drop what is already there, without waiting for more
            try:
                await self.iopub_channel.get_msg(timeout=0)
            except Empty:
                break

    wait_for_ready = _async_wait_for_ready


class CappedClient(NotebookClient):
    """nbclient with a cap on what the kernel's messages may leave in the grader's memory.

    A notebook cell's output is capped per execution (its request's message id): past
    ``max_output_bytes`` the rest is dropped. In the grader's own cells (from index
    ``grader_cells_from`` on) only the harness's results are kept, each at most
    ``max_result_bytes`` and at most ``max_results`` of them: what a student's function prints
    while it is called costs nothing and can push no result out. Widget messages (comms) are
    never kept, and a message nbclient cannot read is dropped instead of raising.
    """

    max_output_bytes = 4 * 1024 * 1024
    max_result_bytes = 1_100_000
    max_results = 0
    grader_cells_from = 1 << 30
    store_widget_state = False

    output_dropped = False

    async def async_execute_cell(self, *args, **kwargs):
        try:
            return await super().async_execute_cell(*args, **kwargs)
        except CellTimeoutError:
            # nbclient leaves a timed-out cell's IOPub reader running (CellTimeoutError is a
            # CellControlSignal): it would go on taking, and dropping, the next cells' messages
            readers = list(self.__dict__.get("_readers", ()))
            for task in readers:
                task.cancel()
            if readers:
                await asyncio.wait(readers, timeout=5)
            raise

    execute_cell = run_sync(async_execute_cell)

    async def _async_poll_output_msg(self, parent_msg_id, cell, cell_index):
        readers = self.__dict__.setdefault("_readers", set())
        task = asyncio.current_task()
        readers.add(task)
        try:
            return await super()._async_poll_output_msg(parent_msg_id, cell, cell_index)
        finally:
            readers.discard(task)

    def process_message(self, msg, cell, cell_index):
        msg_type = msg.get("msg_type") if isinstance(msg, dict) else None
        content = msg.get("content") if isinstance(msg, dict) else None
        if not isinstance(msg_type, str) or not isinstance(content, dict):
            return None
        if msg_type == "status":
            if content.get("execution_state") == "idle":
                raise CellExecutionComplete()
            return None
        if msg_type.startswith("comm"):
            return None  # widget state: the grader reads none of it
        if cell_index >= self.grader_cells_from:
            if not self._keep_result(msg_type, content):
                return None
        else:
            parent = msg.get("parent_header") or {}
            key = parent.get("msg_id") if isinstance(parent, dict) else None
            used = self.__dict__.setdefault("_used", {})
            used[key] = used.get(key, 0) + _size(content)
            if used[key] > self.max_output_bytes:
                self.output_dropped = True
                return None
        try:
            return super().process_message(msg, cell, cell_index)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError):  # a message nbclient cannot read
            self.output_dropped = True
            return None

    def _keep_result(self, msg_type: str, content: dict) -> bool:
        """In a grader's cell: whether this message is a result to keep."""
        data = content.get("data")
        if msg_type != "display_data" or not isinstance(data, dict) or MIME not in data:
            return False
        kept = self.__dict__.get("_results_kept", 0)
        if kept >= self.max_results or _size(data[MIME]) > self.max_result_bytes:
            self.output_dropped = True
            return False
        self.__dict__["_results_kept"] = kept + 1
        return True

    def expect_results(self, count: int) -> None:
        """The next grader's cell may leave at most ``count`` results (room for some forged ones too)."""
        self.max_results = 2 * count + 10
        self.__dict__["_results_kept"] = 0


def _size(content) -> int:
    if content is None:
        return 0
    if isinstance(content, (str, bytes)):
        return len(content)
    if isinstance(content, dict):
        return sum(_size(v) + len(str(k)) for k, v in content.items())
    if isinstance(content, (list, tuple)):
        return sum(_size(v) for v in content)
    return 16


_swept: list[bool] = []  # this process has removed what killed graders left in the temporary folder


class Session:
    """One kernel for one submission, in a work folder of its own that is removed afterwards."""

    def __init__(self, nb, options: Options, source_name: str = "submission.ipynb"):
        self.nb = nb
        self.options = options
        self.source_name = source_name
        self.workdir: Path | None = None
        self.client: NotebookClient | None = None
        self.log = SessionLog()
        self.skip: set[int] = set()
        self._call = None
        self._folders: list[Path] = []  # everything this session made, removed by close()
        self.isolation = None
        self.warm: warm_kernels.WarmParent | None = None
        self._starts = 0
        self.uid: int | None = None  # the kernel's own user, one per session (when the grader is root)
        self._user_to_end: int | None = None  # whose processes to kill when the kernel stops
        self._guard: sandbox.MemoryGuard | None = None

    # --- lifecycle -------------------------------------------------------------------------

    def _prepare_folders(self, uid: int | None) -> tuple[Path, Path]:
        """The work folder and a fresh socket folder and home, all in one session folder: a tmpfs
        of at most ``Options.disk_mib`` where one can be mounted (a warm parent's session folders
        are all on one such tmpfs). Each start finds the work folder as the first did, holding
        the notebook alone: nothing a run wrote there is seen by the next kernel."""
        if self.warm is not None and not self.warm.alive():  # its parent is gone: go on cold
            self.warm, self.workdir = None, None
        if self.workdir is None:
            if self.warm is not None:
                root = self.warm.new_session(uid)
            else:
                if not _swept:
                    _swept.append(True)
                    sandbox.sweep_folders(Path(tempfile.gettempdir()))
                root = Path(tempfile.mkdtemp(prefix=f"jgrade-{os.getpid()}-"))
                if self.isolation.sized_folders:
                    sandbox.mount_tmpfs(root, self.options.disk_mib)
                (root / "work").mkdir()
            self._folders.append(root)
            self.workdir = root / "work"
        else:  # a restart: empty it, as root, without following anything the kernel made
            for entry in os.scandir(self.workdir):
                try:
                    if entry.is_dir(follow_symlinks=False):
                        shutil.rmtree(entry.path, ignore_errors=True)
                    else:
                        os.unlink(entry.path)
                except OSError:
                    continue  # gone already
        import nbformat

        nbformat.write(self.nb, str(self.workdir / self.source_name))
        if uid is not None:
            os.chown(self.workdir / self.source_name, uid, uid)
        ipcdir = self.workdir.parent / f"ipc-{self._starts}"
        home = self.workdir.parent / f"home-{self._starts}"  # used where the kernel has no /tmp of its own
        for path in (ipcdir, home):
            path.mkdir()
        for path in (self.workdir, ipcdir, home):  # the kernel's own: no other kernel's user may look in
            os.chmod(path, 0o700)
            if uid is not None:
                os.chown(path, uid, uid)
        return ipcdir, home

    def start(self) -> None:
        self.isolation = sandbox.probe(self.options)
        if self._starts == 0:
            self.warm = warm_kernels.parent_for(self.options)
        if self.uid is None and self.isolation.unprivileged_user:
            self.uid = sandbox.new_kernel_uid()
        uid = self.uid
        # with a PID namespace of its own, everything the kernel started dies with it; without, its
        # user's processes are killed when it stops
        self._user_to_end = uid if not self.isolation.processes else None
        ipcdir, home = self._prepare_folders(uid)
        self._starts += 1
        if uid is not None and self.options.memory_mib:  # the whole tree's memory, not each process's alone
            self._guard = sandbox.MemoryGuard(uid, self.options.memory_mib * 2**20, self.options.max_processes)
            self.log.memory_guard = self._guard.mechanism
        connection_file = ipcdir / "connection.json"
        km = SandboxKernelManager(kernel_name=self.options.kernel_name, transport="ipc", ip=str(ipcdir / "kernel"),
                                  connection_file=str(connection_file), client_factory=ReadyClient)
        if self.warm is not None:
            km.warm_provisioner = warm_kernels.WarmProvisioner.for_session(self.warm, self.workdir.parent, ipcdir.name,
                                                                           uid)
        else:
            cmd = sandbox.command(self.options, self.isolation, uid=uid, workdir=self.workdir, ipcdir=ipcdir,
                                  connection_file=connection_file)
            km.sandbox_command = self._guard.wrap(cmd) if self._guard is not None else cmd
            km.kernel_uid = uid
        env = sandbox.kernel_env()
        if not self.isolation.filesystem:  # no private /tmp: a fresh home in the session folder
            env.update(HOME=str(home), MPLCONFIGDIR=str(home / ".matplotlib"), IPYTHONDIR=str(home / ".ipython"),
                       JUPYTER_CONFIG_DIR=str(home / ".jupyter"), JUPYTER_RUNTIME_DIR=str(home / ".jupyter" / "runtime"))
        # the grader connects before the kernel has bound its sockets: retry every 10 ms, not 100.
        # (No ZMQ_MAXMSGSIZE: a SUB socket that refuses a message never reconnects, and IOPub
        # would be lost for the rest of the notebook. A message is received whole, at most what
        # the kernel's address space can build, and dropped by the output cap.)
        km.socket_options = {zmq.RECONNECT_IVL: 10}
        self.client = CappedClient(
            self.nb,
            km=km,
            kernel_name=self.options.kernel_name,
            timeout=int(self.options.cell_timeout),
            allow_errors=True,
            interrupt_on_timeout=False,
            shutdown_kernel="immediate",
            startup_timeout=60,
            resources={"metadata": {"path": str(self.workdir)}},
        )
        self.client.max_output_bytes = self.options.max_output_bytes
        self.client.max_result_bytes = self.options.max_value_bytes + 100_000  # a result's JSON around its value
        self.client.grader_cells_from = len(self.nb.cells)  # the grader's own cells go past the notebook's
        # the kernel's own stdout and stderr go nowhere: what it prints reaches the grader only
        # through the capped Jupyter channels
        self.client.start_new_kernel(cwd=str(self.workdir), env=env, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        self.client.start_new_kernel_client()
        if self._guard is not None:
            self._guard.watch()
        self._call = None
        self._install_harness()

    def stop(self) -> None:
        guard, self._guard = self._guard, None
        if guard is not None:
            guard.stop()  # stopping the kernel is not its memory running out
        if self.client is not None and self.client.km is not None:
            try:
                self.client._cleanup_kernel()
            except Exception:  # noqa: BLE001 - a kernel that is already gone is stopped
                pass
        self.client = None
        if guard is not None:  # and every process of its tree, in its cgroup
            guard.close()
            self.log.memory_killed |= guard.tripped
        if self._user_to_end is not None:  # and whatever the kernel left running (no PID namespace)
            sandbox.end_user_processes(self._user_to_end)
            if not self.isolation.filesystem:  # and what it left in the machine's shared places
                sandbox.remove_user_leftovers(self._user_to_end)

    def close(self) -> None:
        self.stop()
        for d in self._folders:
            sandbox.remove_folder(d)

    def __enter__(self) -> Session:
        """The session, its kernel started; closed (kernel stopped, folders removed) on leaving.

        Raises :class:`KernelStartFailed` when no kernel starts (an infrastructure failure).
        """
        try:
            self.start()
        except BaseException as exc:
            self.close()
            if isinstance(exc, Exception):
                raise KernelStartFailed(f"could not start a kernel ({self.options.kernel_name}): {exc}") from exc
            raise
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def restart(self) -> None:
        self.log.restarts += 1
        self.stop()
        self.start()

    # --- the notebook ----------------------------------------------------------------------

    def run_notebook(self) -> None:
        """Run every code cell in order, skipping cells that killed an earlier kernel.

        One run has ``Options.notebook_seconds`` for the notebook's cells: a cell gets at most
        what is left of it, and once it is spent the remaining cells are skipped (in later runs
        too) and recorded in ``log.cells_over_budget``.

        Raises ``KernelLost`` when the kernel dies or cannot be brought back from a timeout;
        the caller restarts and runs again (the offending cell is then skipped).
        """
        start = time.perf_counter()
        client = self.client
        assert client is not None
        budget = self.options.notebook_seconds
        try:
            for index, cell in enumerate(self.nb.cells):
                if cell.cell_type != "code" or index in self.skip:
                    continue
                left = budget - (time.perf_counter() - start)
                if left <= 0:
                    self.skip.add(index)
                    self.log.cells_over_budget.append(index)
                    continue
                client.timeout = max(1, min(int(self.options.cell_timeout), math.ceil(left)))
                self._run_cell(client, cell, index)
        finally:
            client.timeout = int(self.options.cell_timeout)
            self.log.seconds += time.perf_counter() - start

    def _run_cell(self, client, cell, index: int) -> None:
        try:
            client.execute_cell(cell, index)
            self.log.cells_run += 1
            if any(o.get("output_type") == "error" for o in cell.get("outputs", [])):
                self.log.cells_raised.append(index)
        except CellTimeoutError:
            self.log.cells_timed_out.append(index)
            if not self._interrupt():
                self.skip.add(index)
                raise KernelLost("a cell ran past the cell timeout and the kernel did not respond", index) from None
        except DeadKernelError:
            self.skip.add(index)
            self.log.cells_killed_kernel.append(index)
            raise KernelLost("the kernel died while running a cell", index) from None
        except Exception as exc:  # noqa: BLE001 - e.g. a forged, badly signed message
            self.skip.add(index)
            self.log.cells_killed_kernel.append(index)
            raise KernelLost(f"the kernel sent something that cannot be read ({type(exc).__name__})", index) from None
        finally:
            cell.outputs = []  # the grader reads values, never outputs
            self.log.output_dropped |= client.output_dropped

    def _interrupt(self) -> bool:
        """Interrupt the kernel and see whether it answers again within a few seconds."""
        assert self.client is not None
        try:
            run_sync(self.client.km.interrupt_kernel)()
            probe = _cell("pass")
            saved = self.client.timeout
            self.client.timeout = 5
            try:
                self._execute_extra(probe)
            finally:
                self.client.timeout = saved
            return True
        except Exception:  # noqa: BLE001 - whatever went wrong, the kernel is not answering as it should
            return False

    # --- calls -----------------------------------------------------------------------------

    def call(self, name: str, cases: list[dict], first: int = 0) -> list[dict]:
        """Call the student's ``name`` on ``cases[first:]``; one result dict per case reached.

        A case that hangs past its timeout in a way the kernel cannot stop, or that kills the
        kernel, ends the list early: its result is the last one, with status ``timeout`` or
        ``kernel_died``, and the caller restarts the kernel to go on with the next case.
        """
        assert self.client is not None
        if self._call is None:
            raise KernelLost("the harness is not installed")
        cell = _cell(f"{self._call}({name!r}, {json.dumps(json.dumps(cases))}, {first})")
        saved = self.client.timeout
        self.client.timeout = int(self.options.call_timeout * (len(cases) - first) + 10)
        self.client.expect_results(len(cases) - first)
        lost = None
        try:
            self._execute_extra(cell)
        except CellTimeoutError:
            lost = "timeout"
        except DeadKernelError:
            lost = "kernel_died"
        except Exception:  # noqa: BLE001 - e.g. a forged, badly signed message
            lost = "bad_output"
        finally:
            self.client.timeout = saved
            self.client.expect_results(0)
            self.log.output_dropped |= self.client.output_dropped
        results = _results(cell)
        if lost is not None:
            seen = {r["index"] for r in results}
            reached = next((i for i in range(first, len(cases)) if i not in seen), len(cases))
            if reached < len(cases):
                message = {"timeout": f"the call did not return within {self.options.call_timeout:g} s and could not be stopped",
                           "kernel_died": "the kernel died during this call",
                           "bad_output": "the kernel sent a message that cannot be read"}[lost]
                results.append({"index": reached, "status": lost, "message": message})
            raise_after = KernelLost(lost)
            raise_after.results = results  # type: ignore[attr-defined]
            raise raise_after
        return results


    def _install_harness(self) -> None:
        """Send the harness in before the notebook runs, so that it holds the real json, signal and
        display functions whatever the student's code later does to those modules."""
        name = f"_jgrade_call_{secrets.token_hex(6)}"
        install = _cell(
            # exec'd from one string: IPython's input transformers would take 0.1 s over the source itself
            f"exec(compile({HARNESS!r}, 'jgrade_harness', 'exec'))\n"
            + f"{name} = __jgrade_install({MIME!r}, {self.options.max_value_bytes}, {self.options.call_timeout})\n"
            + "del __jgrade_install\n"
            # the grader drops every output, so a figure is never turned into an image
            + "get_ipython().config.InlineBackend.figure_formats = set()\n"
        )
        self._execute_extra(install)
        self._call = name

    def _execute_extra(self, cell) -> None:
        """Run a cell that is not the student's. nbclient stores an executed cell back at its
        index in the notebook, so it gets an index of its own, past the end, removed after."""
        assert self.client is not None
        self.nb.cells.append(cell)
        try:
            self.client.execute_cell(cell, len(self.nb.cells) - 1)
        finally:
            self.nb.cells.pop()


def call_in_process(funcs: dict, name: str, wire: list[dict], *, max_value_bytes: int,
                    call_timeout: float) -> list[dict]:
    """Run the very harness that goes into kernels, here, with ``funcs`` as its user namespace.

    For code the grader trusts (the known-wrong answers, in ``validate`` and the tests): the
    values cross the same JSON boundary as in grading, without a kernel.
    """

    class _IPython:
        def __init__(self):
            self.sent, self.display_pub, self.user_ns = [], self, dict(funcs)

        def publish(self, data, metadata=None):
            payload = data[MIME]
            self.sent.append(json.loads(payload) if isinstance(payload, str) else payload)

    ip = _IPython()
    ns = {"get_ipython": lambda: ip}
    exec(compile(HARNESS, "kernel_harness", "exec"), ns)  # noqa: S102 - our own harness source
    ns["__jgrade_install"](MIME, max_value_bytes, call_timeout)(name, json.dumps(wire), 0)
    return ip.sent


def _results(cell) -> list[dict]:
    out = []
    for o in cell.get("outputs", []):
        data = o.get("data", {}) if o.get("output_type") in ("display_data", "execute_result") else {}
        if MIME in data:
            payload = data[MIME]
            if isinstance(payload, str):
                try:
                    payload = json.loads(payload)
                except (ValueError, RecursionError):  # a forged result nested too deep to parse
                    continue
            if isinstance(payload, dict) and isinstance(payload.get("index"), int) \
                    and not isinstance(payload.get("index"), bool):
                out.append(payload)
    # keep the first result per index, in order
    seen, ordered = set(), []
    for r in out:
        if r["index"] not in seen:
            seen.add(r["index"])
            ordered.append(r)
    return ordered


def _cell(source: str):
    """A code cell of the grader's own: built as ``new_code_cell`` builds it, without validating
    it against the notebook schema (a jsonschema pass of 0.6 ms, a fifth of the cell's round trip)."""
    from nbformat import NotebookNode

    return NotebookNode(cell_type="code", id=secrets.token_hex(4), metadata=NotebookNode(), execution_count=None,
                        source=source, outputs=[])
