"""What ``grader/kernels/compat.py`` relies on in nbclient and jupyter_client is still there.

An upgrade that renames or reshapes one of those internals fails here, by name, before any
kernel starts, instead of somewhere in the middle of a hostile-kernel test (or, worse, by a cap
that silently stops capping). No test here starts a kernel.
"""

from __future__ import annotations

import inspect

import nbformat
import pytest
import traitlets
import zmq
from jupyter_client.asynchronous import AsyncKernelClient
from jupyter_client.manager import AsyncKernelManager, KernelManager
from jupyter_client.provisioning.local_provisioner import LocalProvisioner
from nbclient import NotebookClient
from nbclient import exceptions as nbexc

from grader.kernels import compat

# (library class, attribute, kind, parameters the override or call relies on)
RELIED_ON = [
    (AsyncKernelManager, "context", "trait", ()),
    (AsyncKernelManager, "_context_default", "trait default", ()),
    (AsyncKernelManager, "_created_context", "trait", ()),
    (AsyncKernelManager, "_async_wait", "coroutine", ("pollinterval",)),
    (AsyncKernelManager, "_async_pre_start_kernel", "coroutine", ()),
    (AsyncKernelManager, "provisioner", "attribute", ()),
    (AsyncKernelManager, "kernel_id", "trait", ()),
    (AsyncKernelManager, "kernel_spec", "property", ()),
    (AsyncKernelManager, "connection_file", "trait", ()),
    (AsyncKernelManager, "format_kernel_cmd", "method", ("extra_arguments",)),
    (AsyncKernelClient, "context", "trait", ()),
    (AsyncKernelClient, "_context_default", "trait default", ()),
    (AsyncKernelClient, "_async_wait_for_ready", "coroutine", ("timeout",)),
    (AsyncKernelClient, "wait_for_ready", "coroutine", ("timeout",)),
    (AsyncKernelClient, "_handle_kernel_info_reply", "method", ("msg",)),
    (AsyncKernelClient, "_async_is_alive", "coroutine", ()),
    (AsyncKernelClient, "parent", "trait", ()),
    (NotebookClient, "async_execute_cell", "coroutine", ("cell", "cell_index")),
    (NotebookClient, "execute_cell", "method", ()),
    (NotebookClient, "_async_poll_output_msg", "coroutine", ("parent_msg_id", "cell", "cell_index")),
    (NotebookClient, "process_message", "method", ("msg", "cell", "cell_index")),
    (NotebookClient, "store_widget_state", "trait", ()),
    (NotebookClient, "_cleanup_kernel", "method", ()),
]

# (library function, what its source must still call: the name an override is reached by)
CALLED_BY = [
    (KernelManager._async_start_kernel, "self._async_pre_start_kernel("),
    (KernelManager._async_finish_shutdown, "self._async_wait("),
    (KernelManager._async_kill_kernel, "self._async_wait("),
    (LocalProvisioner.pre_launch, "km.format_kernel_cmd("),
    (NotebookClient.async_start_new_kernel_client, "self.kc.wait_for_ready("),
    (NotebookClient.async_execute_cell, "self._async_poll_output_msg("),
    (NotebookClient.async_execute_cell, 'self.nb["cells"][cell_index] = cell'),
    (NotebookClient._async_poll_output_msg, "self.process_message("),
    (NotebookClient._async_poll_output_msg, "except CellExecutionComplete"),
]

OURS = [(compat.SandboxKernelManager, AsyncKernelManager), (compat.ReadyClient, AsyncKernelClient),
        (compat.CappedClient, NotebookClient)]


def _kind(cls, name: str) -> str:
    raw = inspect.getattr_static(cls, name)
    if isinstance(raw, traitlets.TraitType):
        return "trait"
    if name.endswith("_default") and name[1:-len("_default")] in cls.class_traits():
        if isinstance(raw, traitlets.DefaultHandler) or inspect.isfunction(raw):
            return "trait default"
    if isinstance(raw, property):
        return "property"
    if inspect.iscoroutinefunction(raw):
        return "coroutine"
    if inspect.isfunction(raw):
        return "method"
    return "attribute"


@pytest.mark.parametrize(("cls", "name", "kind", "params"), RELIED_ON,
                         ids=[f"{c.__name__}.{n}" for c, n, _, _ in RELIED_ON])
def test_each_internal_relied_on_is_still_there(cls, name, kind, params):
    assert hasattr(cls, name), f"{cls.__module__}.{cls.__name__}.{name} is gone: see grader/kernels/compat.py"
    assert _kind(cls, name) == kind, f"{cls.__name__}.{name} is no longer a {kind}"
    if params:
        have = list(inspect.signature(inspect.getattr_static(cls, name)).parameters)
        assert [p for p in params if p not in have] == [], f"{cls.__name__}.{name} now takes {have}"


@pytest.mark.parametrize(("function", "call"), CALLED_BY, ids=[f"{f.__qualname__}:{c}" for f, c in CALLED_BY])
def test_each_override_is_still_reached_by_its_name(function, call):
    assert call in inspect.getsource(function), f"{function.__qualname__} no longer has {call!r}"


def test_the_exceptions_relied_on_keep_their_place():
    assert issubclass(nbexc.CellExecutionComplete, nbexc.CellControlSignal)
    assert issubclass(nbexc.CellTimeoutError, nbexc.CellControlSignal)
    assert issubclass(nbexc.DeadKernelError, Exception)


@pytest.mark.parametrize(("ours", "base"), OURS, ids=[o.__name__ for o, _ in OURS])
def test_every_override_is_listed(ours, base):
    """An override added to compat.py without its line in RELIED_ON (and the module's docstring)
    would escape these checks."""
    made_by_traitlets = set(vars(type("Probe", (base,), {})))
    overridden = {n for n in vars(ours) if n not in made_by_traitlets and hasattr(base, n)}
    listed = {n for c, n, _, _ in RELIED_ON if issubclass(base, c)}
    assert overridden - listed == set()
    assert [n for n in overridden if f"``{n}" not in compat.__doc__] == []


def test_every_internal_listed_is_in_the_modules_docstring():
    assert [n for _, n, _, _ in RELIED_ON if f"``{n}" not in compat.__doc__] == []


def test_the_managers_and_clients_sockets_get_the_socket_options():
    """traitlets still takes the overridden ``_context_default``, and the manager still owns it."""
    km = compat.SandboxKernelManager()
    km.socket_options = {zmq.RECONNECT_IVL: 10}
    kc = compat.ReadyClient(parent=km)
    try:
        assert km.context.getsockopt(zmq.RECONNECT_IVL) == 10 and km._created_context
        assert kc.context.getsockopt(zmq.RECONNECT_IVL) == 10 and kc.context is not km.context
        assert compat.ReadyClient.wait_for_ready is compat.ReadyClient._async_wait_for_ready
    finally:
        kc.context.destroy(linger=0)
        km.context.destroy(linger=0)


def _client(cells: int = 1) -> compat.CappedClient:
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1") for _ in range(cells)])
    client = compat.CappedClient(nb)
    client.result_mime = "application/x-test+json"
    client.clear_before_next_output = False  # as async_execute_cell sets it before a cell runs
    return client


def _msg(msg_type: str, content: dict, parent: str = "p") -> dict:
    return {"msg_type": msg_type, "content": content, "parent_header": {"msg_id": parent},
            "header": {"msg_type": msg_type, "msg_id": "m", "date": None}, "metadata": {}}


def test_a_notebook_cells_output_is_kept_up_to_its_cap_by_nbclients_own_process_message():
    client = _client()
    client.max_output_bytes = 100
    cell = client.nb.cells[0]
    client.process_message(_msg("stream", {"name": "stdout", "text": "a" * 50}), cell, 0)
    assert [o["text"] for o in cell.outputs] == ["a" * 50] and not client.output_dropped
    client.process_message(_msg("stream", {"name": "stdout", "text": "b" * 50}), cell, 0)
    assert len("".join(o["text"] for o in cell.outputs)) == 50 and client.output_dropped
    with pytest.raises(nbexc.CellExecutionComplete):
        client.process_message(_msg("status", {"execution_state": "idle"}), cell, 0)


def test_a_grader_cell_keeps_only_results_and_at_most_as_many_as_expected():
    client = _client()
    client.grader_cells_from = 1
    cell = nbformat.v4.new_code_cell("")
    client.expect_results(0)  # room for 10 forged ones
    result = _msg("display_data", {"data": {client.result_mime: "{}"}, "metadata": {}})
    client.process_message(_msg("stream", {"name": "stdout", "text": "noise"}), cell, 1)
    for _ in range(12):
        client.process_message(result, cell, 1)
    assert [o["output_type"] for o in cell.outputs] == ["display_data"] * 10 and client.output_dropped


def test_cleanup_kernel_without_a_kernel_does_nothing():
    client = _client()
    compat.cleanup_kernel(client)
    assert client.km is None
