"""The synthetic class of ``test_similarity``, compared once for every module that reads it."""

from __future__ import annotations

import pytest

from grader import cli, submissions
from grader.similarity import command
from grader.similarity.store import SimilarityStore


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    """The class compared once by the command (two workers), then read back from the gradebook:
    ``(submissions, out, findings)``."""
    from test_similarity import OPTIONS, write_class

    root = tmp_path_factory.mktemp("similarity")
    subs = write_class(root / "submissions")
    out = root / "out"
    assert cli.main(["similarity", str(subs), "--out", str(out), "--workers", "2"]) == 0
    store = SimilarityStore(out / "gradebook.sqlite")
    try:
        findings = command.find(submissions.discover([subs])[0], OPTIONS.with_(workers=1), store)
    finally:
        store.close()
    return subs, out, findings
