"""The record: after any sequence of hand-ins, reverts, regrades, ``--force``, interrupted
batches and grader failures, every output says what the file handed in *now* earns.

A state machine (hypothesis) hands in versions of two notebooks for three students (the same
version again is a revert), adds and removes a second copy of a notebook (Jupyter's
``-Copy1``), and grades the whole class or one student into the same results folder, now and
then with ``--force``, with the batch interrupted after some results, or with the grader failing
on a file. The kernel is replaced by a stand-in that scores a file by the version written in it,
so what is tested is the bookkeeping: which result each output shows. After every batch each
output is compared with a model that knows only which file each student has handed in:

* ``<student>/<notebook>.json``, ``grades.csv``, ``<student>/feedback.md``, the Canvas export and
  the gradebook's latest results all give the score of the file handed in now, once a batch
  that covered it has finished it; a file the grader failed on shows as not graded, never as
  the score of an earlier file;
* ``grades.csv`` has a row for every student ever graded, whoever the last batch covered.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import tempfile
from pathlib import Path
from unittest import mock

import nbformat
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

from exercises.catalog import EXERCISES

from grader.batch import command as batch_command
from grader.batch import run as batch
from grader.options import Options
from grader.outputs import export
from grader.outputs.gradebook import latest_results
from grader.outputs.numbers import score_csv, score_text
from grader.results import SubmissionResult
from grader.seeds import seed_label

SECRET = b"record-secret-0123456789abcdef"
STUDENTS = ("ada", "ben")
NOTEBOOKS = ("01_rigid_motion", "02_velocity_propagation")
#: The score the stand-in gives each version of a file (version 0 is a blank notebook).
SCORES = {0: 0.0, 1: 4.0, 2: 1.5, 3: 2.25}
MAX = {"01_rigid_motion": 4.0, "02_velocity_propagation": 3.0}


def notebook(name: str, version: int) -> str:
    nb = nbformat.v4.new_notebook(metadata={"jacobian": {"exercise": name}})
    nb.cells.append(nbformat.v4.new_code_cell(f"version = {version}", id="answer"))  # the same bytes each time
    return nbformat.writes(nb)


def version_of(path: Path) -> int:
    nb = nbformat.read(path, as_version=4)
    return int(nb.cells[0].source.split("=")[1])


class Stand_in:
    """Grades as the worker pool would, without a kernel: a file scores ``SCORES`` of its version
    (capped at the notebook's points); the files in ``failing`` are grader failures; after
    ``stop_after`` results the batch is interrupted, as Ctrl-C would."""

    def __init__(self):
        self.failing: set[tuple[str, str]] = set()
        self.stop_after: int | None = None
        self.finished: list[tuple[str, str]] = []

    def __call__(self, todo, names, secret, options):
        for count, (sub, digest) in enumerate(todo):
            if self.stop_after is not None and count == self.stop_after:
                raise KeyboardInterrupt
            name = names[sub]
            if (sub.student, name) in self.failing:
                result = SubmissionResult.refused(sub.student, name, MAX[name], "no kernel could start",
                                                  infrastructure=True)
            elif not sub.path.read_text().startswith("{\n"):  # as the grader refuses a broken file
                result = SubmissionResult.refused(sub.student, name, MAX[name], "not a readable notebook")
            else:
                score = min(SCORES[version_of(sub.path)], MAX[name])
                result = SubmissionResult(sub.student, name, score, MAX[name], [],
                                          seed=seed_label(secret, sub.student, name, options.attempt))
            self.finished.append((sub.student, name))
            yield sub, digest, result


class Record(RuleBasedStateMachine):
    def __init__(self):
        super().__init__()
        self.root = Path(tempfile.mkdtemp(prefix="jgrade-record-"))
        self.subs, self.out = self.root / "subs", self.root / "out"
        self.subs.mkdir()
        self.handed_in: dict[tuple[str, str], int] = {}  # what each student's file holds now
        self.history: dict[tuple[str, str], list[int]] = {}  # every version handed in, in order
        self.copies: set[tuple[str, str]] = set()  # where a -Copy1 lies beside the file
        #: What each output must say: the version whose score it shows, or "failed".
        self.shown: dict[tuple[str, str], int | str] = {}
        self.ever: set[str] = set()  # every student a batch covered
        self.graded_ok: set[tuple[str, str, int]] = set()  # files graded (reused next time)
        self.stand_in = Stand_in()

    def teardown(self):
        shutil.rmtree(self.root, ignore_errors=True)

    @initialize()
    def first_hand_in(self):
        self._hand_in("ada", "01_rigid_motion", 0)

    def _hand_in(self, who, name, version):
        folder = self.subs / who
        folder.mkdir(exist_ok=True)
        (folder / f"{name}.ipynb").write_text(notebook(name, version))
        self.handed_in[(who, name)] = version
        self.history.setdefault((who, name), []).append(version)

    @rule(who=st.sampled_from(STUDENTS), name=st.sampled_from(NOTEBOOKS), version=st.sampled_from(sorted(SCORES)))
    def hand_in(self, who, name, version):
        """A first hand-in, a better one, or a revert to an earlier file."""
        self._hand_in(who, name, version)

    @precondition(lambda self: any(len(set(v)) > 1 for v in self.history.values()))
    @rule(data=st.data())
    def revert(self, data):
        """Hand in again a file handed in before (the better grade must not stay)."""
        who, name = data.draw(st.sampled_from(sorted(k for k, v in self.history.items() if len(set(v)) > 1)))
        earlier = data.draw(st.sampled_from(sorted(set(self.history[(who, name)]) - {self.handed_in[(who, name)]})))
        self._hand_in(who, name, earlier)

    @precondition(lambda self: self.handed_in)
    @rule(data=st.data(), version=st.sampled_from(sorted(SCORES)))
    def duplicate(self, data, version):
        """Jupyter's Duplicate: a second file of the same notebook, newer, with other content."""
        who, name = data.draw(st.sampled_from(sorted(self.handed_in)))
        copy = self.subs / who / f"{name}-Copy1.ipynb"
        copy.write_text(notebook(name, version))
        os.utime(copy, (2e9, 2e9))  # newer than the original: the exact name still wins
        self.copies.add((who, name))

    @precondition(lambda self: self.copies)
    @rule(data=st.data())
    def remove_duplicate(self, data):
        who, name = data.draw(st.sampled_from(sorted(self.copies)))
        (self.subs / who / f"{name}-Copy1.ipynb").unlink()
        self.copies.discard((who, name))

    @precondition(lambda self: self.handed_in)
    @rule(only=st.none() | st.sampled_from(STUDENTS), force=st.booleans(),
          stop_after=st.none() | st.integers(0, 3), failing=st.sets(st.sampled_from(
              [(w, n) for w in STUDENTS for n in NOTEBOOKS]), max_size=2))
    def grade(self, only, force, stop_after, failing):
        if only is not None and not (self.subs / only).is_dir():
            only = None
        self.stand_in.failing, self.stand_in.stop_after, self.stand_in.finished = failing, stop_after, []
        path = self.subs if only is None else self.subs / only
        try:
            with mock.patch.object(batch, "_strategy", self.stand_in):
                batch.run(paths=[path], out=self.out, secret=SECRET, options=Options(workers=1, force=force),
                          progress=None)
        except KeyboardInterrupt:
            assert stop_after is not None
        covered = [(w, n) for (w, n) in self.handed_in if only in (None, w)]
        self.ever |= {w for w, _ in covered}
        finished = set(self.stand_in.finished)
        for key in covered:
            version = self.handed_in[key]
            reused = not force and (*key, version) in self.graded_ok
            if reused or key in finished:
                failed = key in failing and not reused
                self.shown[key] = "failed" if failed else version
                if not failed:
                    self.graded_ok.add((*key, version))
        for who in {w for w, _ in covered}:  # the second file is named in its student's feedback, and why
            feedback = (self.out / who / "feedback.md").read_text()
            for name in NOTEBOOKS:
                copy = f"{name}-Copy1.ipynb"
                assert (copy in feedback) == ((who, name) in self.copies), (who, name, feedback)
                if (who, name) in self.copies:
                    assert "was graded instead (its name is exactly the notebook's" in feedback

    @invariant()
    def every_output_says_what_the_file_now_earns(self):
        if not (self.out / "grades.csv").exists():
            return
        rows = {row["student"]: row for row in csv.DictReader(io.StringIO((self.out / "grades.csv").read_text()))}
        assert set(rows) >= self.ever, "grades.csv is the whole gradebook, whoever the last batch covered"
        latest = {(r.student, r.notebook): r for r in latest_results(self.out)}
        canvas = list(csv.reader(io.StringIO(export.canvas(list(latest.values())))))
        header = canvas[0]
        canvas_rows = {row[3]: row for row in canvas[2:]}

        for (who, name), expected in self.shown.items():
            stored = json.loads((self.out / who / f"{name}.json").read_text())
            feedback = (self.out / who / "feedback.md").read_text()
            cell = canvas_rows[who][header.index(EXERCISES[name].title)]
            if expected == "failed":
                assert stored["error"] and latest[(who, name)].infrastructure
                assert rows[who][name] == "" and cell == ""  # no grade yet, never an earlier file's
                assert "could not be graded" in feedback.split(f"## {name}")[1].split("##")[0]
            else:
                score = min(SCORES[expected], MAX[name])
                text = score_csv(score)
                assert stored["score"] == score and stored["error"] is None, (who, name, stored)
                assert latest[(who, name)].score == score and not latest[(who, name)].infrastructure
                assert rows[who][name] == text, (who, name, rows[who])
                assert cell == text
                assert f"Score: **{score_text(score)} / {score_text(MAX[name])}**" in feedback, (who, name, feedback)


TestRecord = Record.TestCase
TestRecord.settings = settings(max_examples=40, stateful_step_count=12, deadline=None, derandomize=True,
                               suppress_health_check=[HealthCheck.too_slow])  # the same sequences every run


# --- an instructor's ordinary mistakes: never a grade changed or lost without a word --------------

def _class(root: Path, files: dict[str, int]) -> Path:
    """``root`` holding ``files`` (relative path -> version), each a notebook the stand-in scores."""
    for rel, version in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        name = next(n for n in NOTEBOOKS if n[:3] in Path(rel).name)
        path.write_text(notebook(name, version))
    return root


def _grade(path: Path, out: Path, secret: bytes = SECRET, **kwargs):
    with mock.patch.object(batch, "_strategy", Stand_in()):
        return batch.run(paths=[path], out=out, secret=secret, options=Options(workers=1), progress=None, **kwargs)


def test_a_flat_folder_named_the_lms_way_is_split_by_login_and_never_merged(tmp_path):
    flat = _class(tmp_path / "downloads", {"ssato_01_rigid_motion.ipynb": 1, "ssato_02_velocity_propagation.ipynb": 2,
                                           "jkim_01_rigid_motion.ipynb": 0, "a_b_01_rigid_motion.ipynb": 3})
    summary = _grade(flat, tmp_path / "out")
    assert summary.students == 3 and summary.submissions == 4
    got = {(r.student, r.notebook): r.score for r in summary.results.values()}
    assert got == {("ssato", "01_rigid_motion"): 4.0, ("ssato", "02_velocity_propagation"): 1.5,
                   ("jkim", "01_rigid_motion"): 0.0, ("a_b", "01_rigid_motion"): 2.25}


@pytest.mark.parametrize(("files", "words"), [
    ({"ann/01_rigid_motion.ipynb": 1, "bob_01_rigid_motion.ipynb": 0}, "lie beside the student folders"),
    ({"ssato_01_rigid_motion.ipynb": 1, "01_rigid_motion.ipynb": 0}, "cannot be told"),
])
def test_a_layout_that_would_merge_students_is_refused_before_anything_is_written(tmp_path, files, words):
    root = _class(tmp_path / "subs", files)
    with pytest.raises(batch.UsageError, match=words) as refused:
        _grade(root, tmp_path / "out")
    assert "<folder>/<student>/<notebook>.ipynb" in str(refused.value)
    assert not (tmp_path / "out").exists()


def test_one_students_own_folder_of_plain_names_is_that_student(tmp_path):
    root = _class(tmp_path / "zoe", {"01_rigid_motion.ipynb": 1, "02_velocity_propagation-Copy1.ipynb": 2})
    summary = _grade(root, tmp_path / "out")
    assert {(r.student, r.notebook) for r in summary.results.values()} == {
        ("zoe", "01_rigid_motion"), ("zoe", "02_velocity_propagation")}


def test_two_files_of_one_notebook_are_chosen_by_the_stated_rule_every_run_and_both_named(tmp_path):
    """The exact name wins over a newer download; of two downloads, the newer; the same every run."""
    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 0, "ann/01_rigid_motion (1).ipynb": 1,
                                      "bob/01_rigid_motion (1).ipynb": 2, "bob/01_rigid_motion (2).ipynb": 3})
    os.utime(root / "ann" / "01_rigid_motion (1).ipynb", (2e9, 2e9))
    os.utime(root / "bob" / "01_rigid_motion (1).ipynb", (2e9, 2e9))
    for _ in range(3):
        summary = _grade(root, tmp_path / "out", )
        assert {r.student: r.score for r in summary.results.values()} == {"ann": 0.0, "bob": 1.5}
        text = batch_command.format_summary(summary, tmp_path / "out")
        assert "set aside: ann: '01_rigid_motion (1).ipynb' is also 01_rigid_motion: '01_rigid_motion.ipynb' was " \
               "graded instead (its name is exactly the notebook's" in text
        assert "set aside: bob: '01_rigid_motion (2).ipynb' is also 01_rigid_motion: '01_rigid_motion (1).ipynb' " \
               "was graded instead (it is the newest of them" in text
    assert "`01_rigid_motion (2).ipynb` is also 01_rigid_motion" in (tmp_path / "out" / "bob" / "feedback.md").read_text()


def test_another_secret_is_refused_on_existing_results_unless_asked_for(tmp_path):
    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1})
    out = tmp_path / "out"
    _grade(root, out)
    before = (out / "ann" / "01_rigid_motion.json").read_bytes()
    other = b"another-secret-0123456789abcdef"
    with pytest.raises(batch.UsageError, match="drawn with another instructor secret.*--new-secret"):
        _grade(root, out, secret=other)
    assert (out / "ann" / "01_rigid_motion.json").read_bytes() == before
    import sqlite3

    with sqlite3.connect(out / "gradebook.sqlite") as db:  # a gradebook from before fingerprints were kept
        db.execute("DELETE FROM settings")
    with pytest.raises(batch.UsageError, match="another instructor secret"):
        _grade(root, out, secret=other)
    _grade(root, out)  # the right secret: accepted, and its fingerprint kept again
    summary = _grade(root, out, secret=other, new_secret=True)
    assert summary.graded_now == 1  # other cases: graded again, not reused
    with pytest.raises(batch.UsageError, match="another instructor secret"):
        _grade(root, out)  # the new secret is the one the results now hold


def test_a_mistyped_secret_file_is_never_created(tmp_path, capsys):
    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1})
    typo = tmp_path / "jgrade-secert.key"
    assert batch_command.main(paths=[root], out=tmp_path / "out", secret_file=typo) == 2
    assert "no such secret file" in capsys.readouterr().err and not typo.exists() and not (tmp_path / "out").exists()
    with mock.patch.object(batch, "_strategy", Stand_in()):
        assert batch_command.main(paths=[root], out=tmp_path / "out", secret_file=typo, new_secret=True,
                                  options=Options(workers=1, sandbox=False, warm_kernels=False)) == 0
    assert typo.exists() and typo.stat().st_mode & 0o077 == 0


def test_the_summary_names_who_could_not_be_graded_and_every_empty_folder_and_missing_notebook(tmp_path):
    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1, "ann/02_velocity_propagation.ipynb": 1,
                                      "bob/01_rigid_motion.ipynb": 0})
    (root / "bob" / "02_velocity_propagation.ipynb").write_text("{ not a notebook")
    (root / "cleo").mkdir()
    stand_in = Stand_in()
    stand_in.failing = {("ann", "02_velocity_propagation")}
    with mock.patch.object(batch, "_strategy", stand_in):
        summary = batch.run(paths=[root], out=tmp_path / "out", secret=SECRET, options=Options(workers=1),
                            progress=None)
    text = batch_command.format_summary(summary, tmp_path / "out")
    assert "NOT GRADED: ann/02_velocity_propagation (the grader failed on it; run again)" in text
    assert "no notebook at all from 1 student(s): cleo" in text
    assert "missing: ann has no 03_explicit_jacobian" in text
    assert summary.empty == ["cleo"] and "cleo" in (tmp_path / "out" / "grades.csv").read_text()


def test_the_report_counts_every_student_and_names_the_empty_folder_and_missing_notebooks(tmp_path):
    from grader.outputs import report

    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1, "bob/02_velocity_propagation.ipynb": 0})
    (root / "cleo").mkdir()
    _grade(root, tmp_path / "out")
    assert report.main(results_dir=tmp_path / "out") == 0
    page = (tmp_path / "out" / "report" / "report.html").read_text()
    assert "<p>3 student(s), 2 submission(s)" in page
    assert "No notebook at all from 1 student(s): <code>cleo</code>." in page
    assert "<tr><td>ann</td><td>02_velocity_propagation, 03_explicit_jacobian" in page


def test_a_regrade_on_other_kernel_versions_says_so(tmp_path):
    from grader.results import RunLog

    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1})
    versions = iter([{"python": "3.11.7", "numpy": "2.4.6"}, {"python": "3.11.7", "numpy": "2.5.0"}])

    class On_versions(Stand_in):
        def __call__(self, todo, names, secret, options):
            mine = next(versions)
            for sub, digest, result in super().__call__(todo, names, secret, options):
                yield sub, digest, result.with_(run=RunLog(kernel_versions=mine))

    for force in (False, True):
        with mock.patch.object(batch, "_strategy", On_versions()):
            summary = batch.run(paths=[root], out=tmp_path / "out", secret=SECRET,
                                options=Options(workers=1, force=force), progress=None)
    assert summary.kernel_changes == {"graded before with other kernel versions: numpy 2.4.6 -> 2.5.0": 1}
    assert "NOTE: 1 submission(s) graded before with other kernel versions: numpy 2.4.6 -> 2.5.0" in \
        batch_command.format_summary(summary, tmp_path / "out")


def test_a_machine_without_the_secret_makes_none_over_results_graded_elsewhere(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    root = _class(tmp_path / "subs", {"ann/01_rigid_motion.ipynb": 1})
    _grade(root, tmp_path / "out")  # graded on the first machine, with its secret
    assert batch_command.main(paths=[root], out=tmp_path / "out") == 2
    assert "no secret on this machine, and the results here were graded with one" in capsys.readouterr().err
    assert not (tmp_path / "config" / "jgrade" / "jgrade-secret.key").exists()
