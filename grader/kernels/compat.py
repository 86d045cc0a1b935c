"""Where the grader leans on nbclient's and jupyter_client's internals: here, and nowhere else.

Each class below is the library's own with a few methods overridden. Some of what they override
or call is private (a leading underscore) or public but undocumented; an upgrade may rename it
without notice. ``tests/grader/test_compat.py`` checks, without starting a kernel, that each name
still exists with the kind listed here, so such an upgrade fails there first.

jupyter_client, ``KernelManager`` / ``AsyncKernelManager`` (:class:`SandboxKernelManager`):

* ``_context_default`` — the default of the ``context`` trait. Called through ``super()``, so
  that the manager still marks the context as its own (``_created_context``) and destroys it.
  Used to set ZeroMQ options on every socket the manager opens.
* ``_async_wait(pollinterval)`` — the loop that waits for a killed kernel to be gone; called by
  ``_async_finish_shutdown`` and ``_async_kill_kernel``. Used to look every 10 ms, not 100.
* ``_async_pre_start_kernel(**kw)`` — where the manager picks its provisioner when its
  ``provisioner`` attribute is still ``None``; called by ``_async_start_kernel`` under that name.
  Used to put in a warm parent's provisioner instead.
* ``provisioner``, ``kernel_id``, ``kernel_spec`` — what a provisioner is given on creation;
  ``connection_file`` — the trait naming the file handed to the kernel's user.
* ``format_kernel_cmd(extra_arguments)`` — public, undocumented: the local provisioner asks it
  for the kernel's command right after the connection file is written. Used to return the
  sandbox's command (and to hand the connection file to the kernel's user).

jupyter_client, ``KernelClient`` / ``AsyncKernelClient`` (:class:`ReadyClient`):

* ``_context_default`` — as for the manager: a client makes a ZeroMQ context of its own.
* ``_async_wait_for_ready(timeout)``, bound as ``wait_for_ready`` in the class body (so it must
  be bound again here). Replaced, without its fixed 0.2 s wait for more startup messages.
* ``_handle_kernel_info_reply(msg)`` and ``_async_is_alive()`` — what the original calls.
* ``parent`` — the trait holding the client's manager, whose socket options it takes.

nbclient, ``NotebookClient`` (:class:`CappedClient`, :func:`cleanup_kernel`):

* ``async_execute_cell``, bound as ``execute_cell`` by ``run_sync`` in the class body (so it must
  be bound again here); it stores the executed cell back at ``nb.cells[cell_index]``.
* ``_async_poll_output_msg(parent_msg_id, cell, cell_index)`` — the IOPub reader of one cell,
  an asyncio task. Tracked, because nbclient leaves it running after a ``CellTimeoutError``.
* ``process_message(msg, cell, cell_index)`` — public, undocumented: called for each IOPub
  message of the cell; it raises ``nbclient.exceptions.CellExecutionComplete`` on the kernel's
  ``idle`` status. Used to cap what a kernel's messages may leave in the grader's memory.
* ``store_widget_state`` — a trait; turned off (widget messages are never kept).
* ``_cleanup_kernel()`` — stops the kernel and closes the client's channels.
"""

from __future__ import annotations

import asyncio
import os
import time
import uuid
from queue import Empty
from typing import TYPE_CHECKING

import zmq
import zmq.asyncio
from jupyter_client.asynchronous import AsyncKernelClient
from jupyter_client.manager import AsyncKernelManager
from jupyter_core.utils import run_sync
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionComplete, CellTimeoutError

if TYPE_CHECKING:
    from grader.kernels.warm import WarmProvisioner


class SandboxKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel command comes from ``sandbox.command``, or whose kernel is
    forked by a warm parent when ``warm_provisioner`` is set (see ``warm.py``)."""

    sandbox_command: list[str] = []
    kernel_uid: int | None = None
    warm_provisioner: WarmProvisioner | None = None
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
    ``grader_cells_from`` on) only the harness's results (display data of type ``result_mime``)
    are kept, each at most ``max_result_bytes`` and at most ``max_results`` of them: what a
    student's function prints while it is called costs nothing and can push no result out.
    Widget messages (comms) are never kept, and a message nbclient cannot read is dropped
    instead of raising.
    """

    max_output_bytes = 4 * 1024 * 1024
    max_result_bytes = 1_100_000
    max_results = 0
    grader_cells_from = 1 << 30
    result_mime = ""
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
        elif not self._within_output_cap(msg, content):
            return None
        try:
            return super().process_message(msg, cell, cell_index)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError):  # a message nbclient cannot read
            self.output_dropped = True
            return None

    def _within_output_cap(self, msg: dict, content: dict) -> bool:
        """In a notebook's cell: whether this message still fits in its execution's output cap."""
        parent = msg.get("parent_header") or {}
        key = parent.get("msg_id") if isinstance(parent, dict) else None
        used = self.__dict__.setdefault("_used", {})
        used[key] = used.get(key, 0) + _size(content)
        if used[key] > self.max_output_bytes:
            self.output_dropped = True
            return False
        return True

    def _keep_result(self, msg_type: str, content: dict) -> bool:
        """In a grader's cell: whether this message is a result to keep."""
        data = content.get("data")
        if msg_type != "display_data" or not isinstance(data, dict) or self.result_mime not in data:
            return False
        kept = self.__dict__.get("_results_kept", 0)
        if kept >= self.max_results or _size(data[self.result_mime]) > self.max_result_bytes:
            self.output_dropped = True
            return False
        self.__dict__["_results_kept"] = kept + 1
        return True

    def expect_results(self, count: int) -> None:
        """The next grader's cell may leave at most ``count`` results (room for some forged ones too)."""
        self.max_results = 2 * count + 10
        self.__dict__["_results_kept"] = 0


def cleanup_kernel(client: NotebookClient) -> None:
    """Stop ``client``'s kernel and close its channels; a kernel that is already gone is stopped.

    Examples
    --------
    >>> import nbformat
    >>> cleanup_kernel(NotebookClient(nbformat.v4.new_notebook()))  # no kernel: nothing to do
    """
    if client.km is None:
        return
    try:
        client._cleanup_kernel()
    except Exception:  # noqa: BLE001 - a kernel that is already gone is stopped
        pass


def _size(content) -> int:
    """Roughly how many bytes a decoded message's content holds.

    Examples
    --------
    >>> _size({"text": "abc", "n": [1, 2]})
    40
    """
    if content is None:
        return 0
    if isinstance(content, (str, bytes)):
        return len(content)
    if isinstance(content, dict):
        return sum(_size(v) + len(str(k)) for k, v in content.items())
    if isinstance(content, (list, tuple)):
        return sum(_size(v) for v in content)
    return 16
