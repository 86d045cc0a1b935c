"""Every default of the grader, in one frozen object. The command line only translates into it."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path


@dataclass(frozen=True)
class Options:
    """How a submission is graded.

    Attributes
    ----------
    cell_timeout : float
        Seconds a top-level notebook cell may run before it is interrupted.
    call_timeout : float
        Seconds one call of a student's function may take on one case.
    max_restarts : int
        Kernel restarts while running the notebook, and again within each task's calls, before
        the rest of that run or task is given up; the next task always starts in a fresh kernel.
    notebook_seconds : float
        Wall-clock budget for one run of the notebook's own cells: the cells left when it is spent
        are skipped (the result says which) and grading goes on with what they defined.
    submission_seconds : float
        Wall-clock budget for a whole submission, restarts included: once spent, no kernel is
        restarted again and the cases not yet tried are ``timeout``.
    judge_seconds : float
        Wall-clock bound for judging one SymPy answer, in a child process (see ``bounded.py``);
        an answer past it is wrong. Four times as much bounds a whole task's judging.
    attempt : str
        Which attempt of the student this is (a Gradescope submission id): each attempt draws
        hidden cases of its own. ``""``, the default, is the first and the local one.
    cases : dict
        Hidden cases per task, overriding the task's own ``k`` (``{"basic_jacobian": 40}``).
    max_value_bytes : int
        Largest encoded return value of one call; a larger one is ``bad_output``.
    max_notebook_bytes : int
        Largest submission file that is graded at all.
    workers : int
        Submissions graded in parallel (0: one per core this process may use).
    pin_workers : bool
        Hold each local worker, with the warm parent and kernels it starts, to a core of its own
        (when there are at least as many usable cores as workers): its kernel and the worker
        answer each other on the same core instead of waking each other across cores.
    force : bool
        Regrade even when the gradebook holds a result for the same content and grader version.
    kernel_name : str
        The Jupyter kernel spec whose name is reported (the command itself comes from ``sandbox``).
    sandbox : bool
        Run kernels under bubblewrap when it is available.
    kernel_python : path, optional
        The Python that runs kernels (default: ``.venv-kernel``, else the grader's own).
    memory_mib, max_processes, max_file_mib, cpu_seconds : int
        rlimits of a kernel: address space, processes of its user, size of a written file, CPU time.
        The memory and the processes of a kernel's whole process tree are held to ``memory_mib``
        and ``max_processes`` too (a cgroup, or a watchdog where none can be made: ``sandbox.MemoryGuard``).
    disk_mib : int
        The size of each of a kernel's writable folders: its work folder, ``/tmp`` and ``/dev/shm``
        are each a tmpfs of its own of at most this size, where they can be made (see ``sandbox.py``).
    max_output_bytes : int
        Output a cell may produce before the rest is dropped (the grader reads values, not output).
    warm_kernels : bool
        Fork each kernel from a warm parent that has imported the libraries once per grader
        process (see ``warm.py``), where the sandbox allows; otherwise every kernel starts cold.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``) whose workers grade the submissions, one
        task each, instead of local processes (see ``cluster.py``); ``workers`` is then unused.
    """

    cell_timeout: float = 60.0
    call_timeout: float = 10.0
    max_restarts: int = 3
    notebook_seconds: float = 120.0
    submission_seconds: float = 600.0
    judge_seconds: float = 20.0
    attempt: str = ""
    cases: dict[str, int] = field(default_factory=dict)
    max_value_bytes: int = 1_000_000
    max_notebook_bytes: int = 64 * 1024 * 1024
    workers: int = 0
    pin_workers: bool = True
    force: bool = False
    kernel_name: str = "python3"
    gradebook: Path | None = None
    #: Isolation of the kernel (see ``sandbox.py``); every limit is per kernel.
    sandbox: bool = True
    kernel_python: Path | None = None
    memory_mib: int = 2048
    max_processes: int = 256
    max_file_mib: int = 64
    disk_mib: int = 256
    cpu_seconds: int = 900
    max_output_bytes: int = 4 * 1024 * 1024
    warm_kernels: bool = True
    scheduler: str | None = None

    def with_(self, **changes) -> "Options":
        return replace(self, **changes)


DEFAULT = Options()


@dataclass(frozen=True)
class SimilarityOptions:
    """How ``jgrade similarity`` compares code (see ``grader/similarity/``).

    Attributes
    ----------
    k : int
        The length of the fingerprinted pieces, in characters of code with names, strings,
        comments and layout taken out (copydetect's noise threshold): a match shorter than
        this is never seen, one this long or longer always is. 15 rather than 20: on the
        labelled class of ``tools/similarity_vs_dolos.py`` it found more of the heavily
        disguised copies (per notebook 0.08 to 0.33) for as many false alarms, AUC 0.973 to 0.978.
    threshold : float
        A pair is shown on the page when one document has at least this share of its code in
        the other (both shares are in the CSV files).
    min_chars : int
        A document with fewer characters than this left to compare (after the released code
        is taken out) is never shown as similar: a few lines alike mean little.
    max_line_chars, max_code_chars : int
        A line with more than ``max_line_chars`` characters of code left once names, strings,
        comments and layout are taken out is left out (a pasted data table); a document is read
        up to its first ``max_code_chars`` characters of that code. Nothing the comparison
        ignores (a long comment, a long string) counts towards either.
    workers : int
        Notebooks compared in parallel (0: one per core this process may use).
    shown : int
        Pairs shown side by side per notebook and per function (the rest are only listed).
    listed : int
        Pairs listed per notebook and per function (the CSV files hold them all).
    common_share, common_min : float, int
        Code most of the class shares is not evidence: a fingerprinted piece found in more than
        ``common_share`` of the students with code in a notebook (or a function), and in at least
        ``common_min`` of them, is left out of every document of it, as the released code is
        (MOSS's ``-m``, Dolos's ``maxFingerprintPercentage``). ``common_share=1`` keeps every piece.
    """

    k: int = 15
    threshold: float = 0.5
    min_chars: int = 60
    max_line_chars: int = 1000
    max_code_chars: int = 100_000
    workers: int = 0
    shown: int = 20
    listed: int = 200
    common_share: float = 0.3
    common_min: int = 5

    def with_(self, **changes) -> "SimilarityOptions":
        return replace(self, **changes)

    @property
    def key(self) -> str:
        """What the figures depend on, for the gradebook (not the threshold: only what is shown)."""
        return f"k={self.k};lines<={self.max_line_chars};chars<={self.max_code_chars}"
