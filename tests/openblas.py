"""Which OpenBLAS kernels a process runs, and an ``OPENBLAS_CORETYPE`` that makes another process run others.

The tests that grading does not depend on the BLAS start a Python or a student's kernel with
another core type than this process's OpenBLAS runs, and check that it took: OpenBLAS reads the
setting once, when it is loaded, so this process keeps its own kernels whatever its environment
says afterwards.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys

#: Code that defines ``openblas_corename()``: the name of the CPU whose kernels the OpenBLAS this
#: process loaded (NumPy's) runs, or ``None`` when there is no OpenBLAS to ask. It runs here, in
#: plain Pythons and in students' kernels (which have ``/proc`` of their own).
CORENAME_SOURCE = '''
def openblas_corename():
    import ctypes
    import numpy  # noqa: F401 - loads NumPy's OpenBLAS
    with open("/proc/self/maps") as maps:
        paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line})
    for path in paths:
        library = ctypes.CDLL(path)
        for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename64_",
                     "openblas_get_corename"):
            get = getattr(library, name, None)
            if get is not None:
                get.restype = ctypes.c_char_p
                return get().decode()
    return None
'''

#: Core types to try, x86's and ARM's: the first that changes the kernels is used.
CORETYPES = ("Haswell", "Sandybridge", "Nehalem", "SkylakeX", "Prescott", "NEOVERSEN1", "CORTEXA57", "ARMV8")


def corename() -> str | None:
    """The core whose kernels this process's OpenBLAS runs."""
    namespace: dict = {}
    exec(CORENAME_SOURCE, namespace)  # noqa: S102 - our own source
    return namespace["openblas_corename"]()


def corename_with(coretype: str, python: str = sys.executable) -> str | None:
    """The core a fresh ``python`` runs with ``OPENBLAS_CORETYPE=coretype``."""
    code = CORENAME_SOURCE + "\nprint(openblas_corename())\n"
    out = subprocess.run([python, "-c", code], env={**os.environ, "OPENBLAS_CORETYPE": coretype},
                         capture_output=True, text=True, timeout=60, check=True).stdout.strip().splitlines()
    return out[-1] if out and out[-1] != "None" else None


@functools.lru_cache(maxsize=1)
def other_coretype() -> str | None:
    """An ``OPENBLAS_CORETYPE`` under which another process runs other kernels than this one;
    ``None`` when this machine's OpenBLAS runs one kind only (or there is none)."""
    mine = corename()
    if mine is None:
        return None
    for coretype in CORETYPES:
        theirs = corename_with(coretype)
        if theirs is not None and theirs.lower() != mine.lower():
            return coretype
    return None
